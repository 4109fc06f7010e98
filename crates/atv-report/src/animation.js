// The animation page's script (crates/atv-report/src/animation.rs writes it inline).
(function () {
  "use strict";
  var root = document.documentElement;
  window.addEventListener("error", function (event) {
    root.setAttribute("data-error", String(event.message));
  });
  var frames = Array.prototype.slice.call(document.querySelectorAll("svg.frame"));
  var times = frames.map(function (f) { return parseFloat(f.getAttribute("data-time-s")); });
  var slider = document.getElementById("slider");
  var button = document.getElementById("play");
  var clock = document.getElementById("clock");
  var speed = document.getElementById("speed");
  var number = function (element, name) { return parseFloat(element.getAttribute(name)); };
  var plots = Array.prototype.slice.call(document.querySelectorAll("figure.history")).map(function (figure) {
    var svg = figure.querySelector("svg.plot");
    return {
      values: figure.getAttribute("data-values").split(" "),
      cursor: figure.querySelector(".cursor"),
      dot: figure.querySelector(".dot"),
      readout: figure.querySelector(".value"),
      t0: number(svg, "data-t0"), t1: number(svg, "data-t1"),
      x0: number(svg, "data-x0"), x1: number(svg, "data-x1"),
      v0: number(svg, "data-v0"), v1: number(svg, "data-v1"),
      y0: number(svg, "data-y0"), y1: number(svg, "data-y1")
    };
  });
  var current = 0;
  function show(index) {
    index = Math.max(0, Math.min(frames.length - 1, index));
    frames[current].classList.remove("current");
    frames[index].classList.add("current");
    current = index;
    slider.value = String(index);
    clock.textContent = "t = " + times[index].toFixed(3) + " s";
    plots.forEach(function (p) {
      var x = p.t1 > p.t0 ? p.x0 + (times[index] - p.t0) / (p.t1 - p.t0) * (p.x1 - p.x0) : p.x0;
      p.cursor.setAttribute("x1", x.toFixed(2));
      p.cursor.setAttribute("x2", x.toFixed(2));
      var text = p.values[index];
      p.readout.textContent = text;
      if (text === "-") {
        p.dot.setAttribute("visibility", "hidden");
      } else {
        var v = parseFloat(text);
        var y = p.y0 + (v - p.v0) / (p.v1 - p.v0) * (p.y1 - p.y0);
        p.dot.setAttribute("cx", x.toFixed(2));
        p.dot.setAttribute("cy", y.toFixed(2));
        p.dot.removeAttribute("visibility");
      }
    });
  }
  // The last frame at or before time t.
  function frameAt(t) {
    var low = 0, high = times.length - 1;
    while (low < high) {
      var mid = (low + high + 1) >> 1;
      if (times[mid] <= t) { low = mid; } else { high = mid - 1; }
    }
    return low;
  }
  // Playback on a timer (30 steps a second), the playhead moved by the time that passed.
  var STEP_MS = 1000 / 30;
  var playing = false, playhead = 0, last = 0, timer = null;
  function tick() {
    var now = window.performance.now();
    playhead += (now - last) / 1000 * parseFloat(speed.value);
    last = now;
    show(frameAt(playhead));
    if (playhead >= times[times.length - 1]) { pause(); return; }
    timer = window.setTimeout(tick, STEP_MS);
  }
  function play() {
    if (current >= frames.length - 1) { show(0); }
    playhead = times[current];
    last = window.performance.now();
    playing = true;
    button.textContent = "Pause";
    timer = window.setTimeout(tick, STEP_MS);
  }
  function pause() {
    playing = false;
    if (timer !== null) { window.clearTimeout(timer); timer = null; }
    button.textContent = "Play";
  }
  button.addEventListener("click", function () { if (playing) { pause(); } else { play(); } });
  slider.addEventListener("input", function () { pause(); show(parseInt(slider.value, 10)); });
  show(0);
  // #t=SECONDS opens the page at that instant.
  var at = /^#t=([0-9.eE+-]+)$/.exec(window.location.hash);
  if (at) { show(frameAt(parseFloat(at[1]))); }
  // #selftest: every frame shown, then a second played at 1x (a headless browser runs
  // it in virtual time), then paused; the result marked on <html>.
  if (window.location.hash === "#selftest") {
    for (var i = 0; i < frames.length; i++) { show(i); }
    show(0);
    speed.value = "1";
    button.click();
    window.setTimeout(function () {
      var played = times[current] - times[0];
      button.click();
      var one = document.querySelectorAll("svg.frame.current").length === 1;
      var moved = times.length < 2 || times[times.length - 1] - times[0] < 1 || (played > 0.5 && played < 1.5);
      root.setAttribute("data-played-s", played.toFixed(3));
      root.setAttribute("data-selftest", one && moved && !playing ? "passed" : "failed");
    }, 1000);
  }
  root.setAttribute("data-frames", String(frames.length));
  root.setAttribute("data-ready", "true");
})();
