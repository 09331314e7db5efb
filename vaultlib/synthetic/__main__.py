"""``python -m vaultlib.synthetic``: regenerate the synthetic trials in data/trials."""

from vaultlib.synthetic.build import main

if __name__ == "__main__":
    main()
