"""The data tags the book's pages are conditioned on (vaultlib.synthetic.data_tags)."""

from own_data_sets import write_other_gymnast

from vaultlib import film
from vaultlib.synthetic import data_tags


def test_the_default_data_have_truth_and_are_the_reconstruction():
    trials, truths = film.load_trials(), film.load_truths()
    assert data_tags(trials, truths) == {"truth", "default_data"}
    assert data_tags(trials, {}) == set()  # no truth: a user's film like any other
    partial = {k: v for k, v in truths.items() if k != trials[0].name}
    assert "truth" not in data_tags(trials, partial)  # every trial needs its truth
    assert data_tags([], {}) == set()


def test_another_gymnast_is_neither(tmp_path):
    write_other_gymnast(tmp_path)
    assert data_tags(film.load_trials(tmp_path), film.load_truths(tmp_path)) == set()
    mixed = [*film.load_trials(), *film.load_trials(tmp_path)]  # one foreign trial is enough
    assert "default_data" not in data_tags(mixed, film.load_truths())
