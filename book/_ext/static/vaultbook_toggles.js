/* Both drawers open on a phone (issue #28).

   sphinx-book-theme 1.3 draws its own sidebar buttons (.primary-toggle, .secondary-toggle) in
   the article header, and pydata-sphinx-theme 0.17 draws a second pair in its top navbar,
   hidden in this layout. Each theme script binds only document.querySelector(selector), the
   first, hidden button of each class (pydata-sphinx-theme issue 2451): tapping the visible
   one showed its tooltip and opened nothing. Here every other button of each class passes its
   click to the first one, so the themes' own code runs: on a narrow screen pydata-sphinx-theme
   opens the sidebar as a modal drawer (a tap outside it or Escape closes it), on a wide one
   sphinx-book-theme collapses or restores the primary sidebar. The click is taken in the
   capture phase and stopped, so a theme release that binds every button does not open the
   drawer twice. A tap on an "on this page" link in an open drawer closes it once the page has
   scrolled there (the theme leaves it open over the section the reader asked for). */
(function () {
  "use strict";
  var TOGGLES = [".primary-toggle", ".secondary-toggle"];
  var DRAWERS = "#pst-primary-sidebar-modal, #pst-secondary-sidebar-modal";

  function hideTooltip(button) {
    var bs = window.bootstrap;
    var tip = bs && bs.Tooltip && bs.Tooltip.getInstance(button);
    if (tip) tip.hide();
  }

  function closeOnLink(event) {
    var link = event.target.closest && event.target.closest("a[href]");
    var drawer = link && link.closest(DRAWERS);
    if (!drawer || !drawer.open) return;
    var url = new URL(link.href, location.href);
    if (url.hash && url.href.split("#")[0] === location.href.split("#")[0]) {
      window.setTimeout(function () {
        drawer.close();
      }, 0); // after the browser has followed the link
    }
  }

  function bind() {
    document.addEventListener("click", closeOnLink);
    TOGGLES.forEach(function (selector) {
      var buttons = document.querySelectorAll(selector);
      var bound = buttons[0]; // the one the themes' scripts listen to
      Array.prototype.slice.call(buttons, 1).forEach(function (button) {
        button.addEventListener(
          "click",
          function (event) {
            event.preventDefault();
            event.stopImmediatePropagation();
            hideTooltip(button);
            button.blur(); // as the theme does for its own button: no tooltip left on focus
            bound.click();
          },
          true
        );
      });
    });
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", bind);
  else bind();
})();
