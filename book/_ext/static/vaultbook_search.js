/* The search page, served or opened from disk (issue #28).

   * One entry per page: Sphinx lists a page once per kind of match (its text, and each
     glossary term or other object whose name matches), so a query for a glossary word listed
     the Glossary two or three times. Here only the best-scoring entry of each page is kept,
     and an object's entry shows the excerpt of its block (a glossary term with its
     definition) instead of a bare "(glossary term)".
   * Excerpts from disk: Sphinx's searchtools.js fetch()es each result page for its excerpt,
     which a browser refuses for file:// URLs (three console errors per result, no excerpt).
     Opened from disk, this page answers those requests from _static/vaultbook_pages.js, the
     main text of every page (ids kept, images and scripts left out) that book/_ext/
     vaultbook_offline.py writes at the end of the build. Served over http nothing changes. */
(function () {
  "use strict";
  var STATIC = new URL(".", document.currentScript.src).href; // .../_static/
  var ROOT = new URL("..", STATIC).href;

  if (typeof Search !== "undefined" && Search._performSearch) {
    var performSearch = Search._performSearch;
    Search._performSearch = function () {
      var results = performSearch.apply(this, arguments);
      // results are shown from the last (best) to the first: keep each page's last entry
      var seen = {};
      var kept = [];
      for (var i = results.length - 1; i >= 0; i--) {
        var result = results[i].slice();
        if (seen[result[0]]) continue;
        seen[result[0]] = true;
        result[3] = ""; // no description: the page's excerpt instead
        kept.unshift(result);
      }
      return kept;
    };
  }

  if (typeof Search !== "undefined" && Search.htmlToText) {
    var htmlToText = Search.htmlToText;
    Search.htmlToText = function (html, anchor) {
      var text = htmlToText.apply(this, arguments);
      if (!anchor) return text;
      var doc = new DOMParser().parseFromString(html, "text/html");
      var block = doc.querySelector('[role="main"] ' + anchor);
      if (block && block.tagName === "DT" && block.nextElementSibling) {
        text += " " + block.nextElementSibling.textContent; // a term and its definition
      }
      return text;
    };
  }

  if (location.protocol !== "file:") return;

  var pages = null;
  function loadPages() {
    if (!pages) {
      pages = new Promise(function (resolve) {
        var script = document.createElement("script");
        script.src = STATIC + "vaultbook_pages.js";
        script.onload = function () {
          resolve(window.VAULTBOOK_PAGES || {});
        };
        script.onerror = function () {
          resolve({});
        };
        document.head.appendChild(script);
      });
    }
    return pages;
  }

  var realFetch = window.fetch;
  window.fetch = function (input) {
    var url = new URL(typeof input === "string" ? input : input.url, location.href);
    if (url.protocol !== "file:") return realFetch.apply(this, arguments);
    var href = url.href.split("#")[0].split("?")[0];
    var doc = href.indexOf(ROOT) === 0 ? href.slice(ROOT.length).replace(/\.html$/, "") : "";
    return loadPages().then(function (texts) {
      return new Response(texts[doc] || "", {
        status: 200,
        headers: { "Content-Type": "text/html; charset=utf-8" },
      });
    });
  };
})();
