/* Figures stay legible on a phone (issue #14).

   Every figure's PNG is drawn at DPI with no text under SMALL_PT points, so shown at
   natural_width * 72 / dpi CSS px its smallest text is SMALL_PT px high. The theme shrinks
   images to the column (max-width: 100%): on a 390 px phone a 9 in figure would show its
   9 pt text at ~5 px. Here each output or figure image keeps at least the display width at
   which that text is MIN_TEXT_PX px, natural_width * MIN_TEXT_PX / (SMALL_PT * dpi / 72)
   (dpi: the image's data-dpi, else DPI), and its box scrolls sideways (.vaultbook-scroll in
   vaultbook.css) instead of the page. An image already at least that wide is left alone, so
   the desktop page is as before.

   The three constants mirror vaultlib/views/style.py; tests/views/test_style.py fails if
   they differ. */
(function () {
  "use strict";
  var SMALL_PT = 9; // style.SMALL_PT: the smallest text of any figure (pt)
  var DPI = 144; // style.DPI: pixels per inch of the figures' PNGs
  var MIN_TEXT_PX = 9; // style.MIN_TEXT_PX: the smallest text a reader is shown (CSS px)
  var IMAGES = "main div.cell_output img, main figure img";
  var BOX = "figure, .vaultbook-explorer, .animation, div.output, div.cell_output";

  function minWidth(img) {
    var dpi = Number(img.getAttribute("data-dpi")) || DPI;
    return (img.naturalWidth * MIN_TEXT_PX) / ((SMALL_PT * dpi) / 72);
  }

  function layout() {
    var imgs = Array.prototype.slice.call(document.querySelectorAll(IMAGES));
    // writes, then one read of the unconstrained widths, then writes: a single reflow
    imgs.forEach(function (img) {
      img.style.minWidth = "";
      var box = img.parentElement && img.parentElement.closest(BOX);
      if (box) box.classList.remove("vaultbook-scroll");
    });
    var shown = imgs.map(function (img) {
      return img.getBoundingClientRect().width;
    });
    imgs.forEach(function (img, i) {
      img.setAttribute("data-laid-out", img.naturalWidth);
      if (!img.naturalWidth) return;
      var min = minWidth(img);
      if (shown[i] + 0.5 >= min) return;
      img.style.minWidth = Math.ceil(min) + "px";
      var box = img.parentElement && img.parentElement.closest(BOX);
      if (box) box.classList.add("vaultbook-scroll");
    });
  }

  var pending = false;
  function schedule() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(function () {
      pending = false;
      layout();
    });
  }

  window.addEventListener("load", function () {
    layout();
    // an image loading late lays out again; the explorer's or the animation's next frame,
    // of the same size, does not (that would reset the scroll of its box)
    document.querySelectorAll(IMAGES).forEach(function (img) {
      img.addEventListener("load", function () {
        if (String(img.naturalWidth) !== img.getAttribute("data-laid-out")) schedule();
      });
    });
  });
  window.addEventListener("resize", schedule);

  /* A displayed equation wider than the column scrolls in its own box (vaultbook.css); say so
     under it, as under a wide figure. MathJax typesets after load: wait for it. */
  function markEquations() {
    document.querySelectorAll('mjx-container[display="true"]').forEach(function (eq) {
      eq.classList.toggle("vaultbook-wide-eq", eq.scrollWidth > eq.clientWidth + 1);
    });
  }
  window.addEventListener("load", function () {
    var ready = window.MathJax && MathJax.startup && MathJax.startup.promise;
    (ready ? MathJax.startup.promise : Promise.resolve()).then(markEquations);
  });
  window.addEventListener("resize", function () {
    window.requestAnimationFrame(markEquations);
  });
})();
