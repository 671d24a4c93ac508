// Tap-to-zoom for figures (issue 23): a figure image shown smaller than its file (the PNGs are
// 2x, multi-panel figures 1560 px) opens at full resolution in a scrollable overlay; a second
// tap (or Escape) closes it. Nothing is loaded: the overlay shows the same file.
document.addEventListener("DOMContentLoaded", function () {
  function close() { var z = document.querySelector("div.cbfkit-zoom"); if (z) z.remove(); }
  document.querySelectorAll(".bd-article figure img").forEach(function (img) {
    img.classList.add("cbfkit-zoomable");
    img.setAttribute("title", "Tap to enlarge");
    img.addEventListener("click", function () {
      if (img.naturalWidth <= img.clientWidth) return;
      var z = document.createElement("div");
      z.className = "cbfkit-zoom";
      z.setAttribute("role", "dialog");
      z.setAttribute("aria-label", "Enlarged figure; tap to close");
      var p = document.createElement("p");
      p.textContent = "Tap to close";
      var big = document.createElement("img");
      big.src = img.currentSrc || img.src;
      big.alt = img.alt;
      z.appendChild(p); z.appendChild(big);
      z.addEventListener("click", close);
      document.body.appendChild(z);
    });
  });
  document.addEventListener("keydown", function (e) { if (e.key === "Escape") close(); });
});
