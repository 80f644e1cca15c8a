/* mecatrail viewer: a self-contained top view, time slider, plots and readout of a train's
 * motion. Reads its data from <script type="application/json" id="mecatrail-data"> and
 * draws on <canvas>; fetches nothing. Inlined into the page by mecatrail.present.viewer.
 *
 * Interpolation between samples t_i <= t <= t_{i+1}, h = t_{i+1} - t_i, s = (t - t_i)/h:
 *   coordinates: cubic Hermite with their rates,
 *     q(t) = h00 q_i + h10 h qdot_i + h01 q_{i+1} + h11 h qdot_{i+1},
 *     h00 = 2s^3 - 3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2;
 *   rates and extra columns: linear, (1 - s) a_i + s a_{i+1}.
 * Test hooks: window.mecatrail.seek(t), window.mecatrail.state(), timeAxes(), data-t on the root.
 */
(function () {
  "use strict";
  var root = document.getElementById("mecatrail");
  var spec = JSON.parse(document.getElementById("mecatrail-data").textContent);

  // ---- data ------------------------------------------------------------------------------
  function decode(b64) {
    var bin = atob(b64), n = bin.length, bytes = new Uint8Array(n);
    for (var i = 0; i < n; i++) bytes[i] = bin.charCodeAt(i);
    return new Float64Array(bytes.buffer);
  }
  var names = spec.columns;              // t, coordinates, rates, extras
  var N = spec.samples, ncol = names.length;
  var flat = decode(spec.data);          // column-major, ncol x N
  var col = Object.create(null);
  for (var c = 0; c < ncol; c++) col[names[c]] = flat.subarray(c * N, (c + 1) * N);
  var T = col.t, t0 = T[0], t1 = T[N - 1];
  var coords = spec.coordinates, rates = spec.rates, extras = spec.extras;
  var rateOf = Object.create(null);
  coords.forEach(function (q, k) { rateOf[q] = rates[k]; });
  var dtMedian = (function () {
    if (N < 2) return 0;
    var d = [];
    for (var i = 1; i < N; i++) d.push(T[i] - T[i - 1]);
    d.sort(function (a, b) { return a - b; });
    return d[d.length >> 1];
  })();

  function locate(t) {                   // i with T[i] <= t < T[i+1] (clamped)
    if (N < 2 || t <= t0) return 0;
    if (t >= t1) return N - 2;
    var lo = 0, hi = N - 1;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (T[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }

  var current = { t: t0, i: 0, s: 0 };
  function setTime(t) {
    if (!(t >= t0)) t = t0;              // also catches NaN
    if (t > t1) t = t1;
    var i = locate(t), s = 0;
    if (N >= 2) {
      var h = T[i + 1] - T[i];
      s = (t - T[i]) / h;
      if (s >= 1) { i += 1; s = 0; }
      if (i >= N - 1) { i = N - 1; s = 0; }
    }
    current = { t: t, i: i, s: s };
  }
  function value(name) {
    var a = col[name], i = current.i, s = current.s;
    if (s === 0) return a[i];
    if (rateOf[name] !== undefined) {
      var d = col[rateOf[name]], h = T[i + 1] - T[i];
      var s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * a[i] + (s3 - 2 * s2 + s) * h * d[i] +
        (-2 * s3 + 3 * s2) * a[i + 1] + (s3 - s2) * h * d[i + 1];
    }
    return (1 - s) * a[i] + s * a[i + 1];
  }
  function state() {
    var out = Object.create(null);     // column names are data: "__proto__" is a name too
    out.t = current.t;
    for (var c = 1; c < ncol; c++) out[names[c]] = value(names[c]);
    return out;
  }
  function poses() {                     // [x, y, heading] of every body
    var heading = 0;
    return spec.bodies.map(function (b) {
      heading += value(b.angle);        // lead: psi; trailer k: + alpha_k (eq. 24)
      return [value(b.x), value(b.y), heading];
    });
  }

  // ---- page --------------------------------------------------------------------------------
  function el(tag, attrs, parent) {
    var e = document.createElement(tag);
    for (var k in attrs) {
      if (k === "text") e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }
  var view = root.querySelector(".mt-view");
  var top = el("canvas", { "class": "mt-top", "aria-label": "top view of the train" }, view);
  var slider = root.querySelector(".mt-slider");
  slider.min = String(t0);
  slider.max = String(t1);
  slider.step = "any";
  slider.value = String(t0);
  var playBtn = root.querySelector(".mt-play");
  var speedSel = root.querySelector(".mt-speed");
  var loopBox = root.querySelector(".mt-loop");
  var clock = root.querySelector(".mt-clock");
  var readout = root.querySelector(".mt-readout tbody");
  var plotsBox = root.querySelector(".mt-plots");

  var cells = Object.create(null);
  var derived = spec.bodies.slice(1).map(function (b) { return b.heading; });
  var rowNames = coords.concat(derived, rates, extras);
  var chosen = Object.create(null);
  spec.plots.forEach(function (n) { chosen[n] = true; });
  rowNames.forEach(function (n) {
    var tr = el("tr", { "data-name": n }, readout);
    var box = el("input", { type: "checkbox", title: "plot " + n }, el("td", {}, tr));
    var isDerived = derived.indexOf(n) >= 0;
    box.checked = !!chosen[n];
    box.disabled = isDerived;
    box.addEventListener("change", function () { chosen[n] = box.checked; buildPlots(); render(); });
    el("td", { "class": "mt-name", text: n + (isDerived ? " (derived)" : "") }, tr);
    cells[n] = el("td", { "class": "mt-value" }, tr);
    el("td", { "class": "mt-unit", text: spec.units[n] || "" }, tr);
  });

  // ---- top view: camera ----------------------------------------------------------------------
  var cam = { x: 0, y: 0, s: 100, follow: false, moved: false };
  var size = { w: 10, h: 10, dpr: 1 };
  function bounds() {
    var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    function add(x, y) {
      if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
    }
    spec.bodies.forEach(function (b) {
      var X = col[b.x], Y = col[b.y];
      for (var i = 0; i < N; i++) add(X[i], Y[i]);
    });
    if (spec.reference) {
      spec.reference.x.forEach(function (x, i) { add(x, spec.reference.y[i]); });
    }
    var m = 1.3 * spec.reach + 0.05;
    return [x0 - m, x1 + m, y0 - m, y1 + m];
  }
  var box0 = bounds();
  function fit() {
    cam.x = (box0[0] + box0[1]) / 2;
    cam.y = (box0[2] + box0[3]) / 2;
    cam.s = Math.min(size.w / (box0[1] - box0[0]), size.h / (box0[3] - box0[2]));
    cam.follow = false;
    cam.moved = false;
  }
  function sx(x) { return size.w / 2 + (x - cam.x) * cam.s; }
  function sy(y) { return size.h / 2 - (y - cam.y) * cam.s; }
  function zoom(factor, px, py) {
    if (px === undefined) { px = size.w / 2; py = size.h / 2; }
    var wx = cam.x + (px - size.w / 2) / cam.s, wy = cam.y - (py - size.h / 2) / cam.s;
    cam.s = Math.max(1e-3, Math.min(1e6, cam.s * factor));
    cam.moved = true;
    cam.x = wx - (px - size.w / 2) / cam.s;
    cam.y = wy + (py - size.h / 2) / cam.s;
  }
  var drag = null;
  top.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY };
    cam.follow = false;
    cam.moved = true;
    top.setPointerCapture(e.pointerId);
  });
  top.addEventListener("pointermove", function (e) {
    if (!drag) return;
    cam.x -= (e.clientX - drag.x) / cam.s;
    cam.y += (e.clientY - drag.y) / cam.s;
    drag = { x: e.clientX, y: e.clientY };
    render();
  });
  top.addEventListener("pointerup", function () { drag = null; });
  top.addEventListener("wheel", function (e) {
    e.preventDefault();
    var r = top.getBoundingClientRect();
    zoom(Math.exp(-e.deltaY * 0.0015), e.clientX - r.left, e.clientY - r.top);
    render();
  }, { passive: false });
  root.querySelector(".mt-zoom-in").addEventListener("click", function () { zoom(1.25); render(); });
  root.querySelector(".mt-zoom-out").addEventListener("click", function () { zoom(0.8); render(); });
  root.querySelector(".mt-fit").addEventListener("click", function () { fit(); render(); });
  root.querySelector(".mt-follow").addEventListener("click", function () {
    cam.follow = !cam.follow; render();
  });

  // ---- top view: drawing -------------------------------------------------------------------
  function niceStep(raw) {
    var p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
    return (f < 2 ? 2 : f < 5 ? 5 : 10) * p;
  }
  function poly(g, pts, x, y, h) {
    var c = Math.cos(h), s = Math.sin(h);
    g.beginPath();
    for (var k = 0; k < pts.length; k++) {
      var px = x + c * pts[k][0] - s * pts[k][1], py = y + s * pts[k][0] + c * pts[k][1];
      if (k === 0) g.moveTo(sx(px), sy(py)); else g.lineTo(sx(px), sy(py));
    }
  }
  function drawGrid(g) {
    var step = niceStep(60 / cam.s);
    var xa = cam.x - size.w / 2 / cam.s, xb = cam.x + size.w / 2 / cam.s;
    var ya = cam.y - size.h / 2 / cam.s, yb = cam.y + size.h / 2 / cam.s;
    g.strokeStyle = "#e6e6e6";
    g.lineWidth = 1;
    g.beginPath();
    for (var x = Math.ceil(xa / step) * step; x <= xb; x += step) {
      g.moveTo(sx(x), 0); g.lineTo(sx(x), size.h);
    }
    for (var y = Math.ceil(ya / step) * step; y <= yb; y += step) {
      g.moveTo(0, sy(y)); g.lineTo(size.w, sy(y));
    }
    g.stroke();
    g.fillStyle = "#555";
    g.font = "11px sans-serif";
    g.fillText("grid " + Number(step.toPrecision(3)) + " m", 8, size.h - 8);
  }
  function drawMap(g) {
    // obstacles filled grey (holes open: even-odd), walls as a dark line
    var m = spec.map;
    if (!m) return;
    function rings(list) {
      list.forEach(function (ring) {
        ring.forEach(function (p, k) {
          if (k === 0) g.moveTo(sx(p[0]), sy(p[1])); else g.lineTo(sx(p[0]), sy(p[1]));
        });
        g.closePath();
      });
    }
    g.save();
    g.beginPath();
    m.obstacles.forEach(rings);
    g.fillStyle = "#9e9e9e";
    g.fill("evenodd");
    g.strokeStyle = "#595959";
    g.lineWidth = 0.8;
    g.stroke();
    if (m.walls) {
      g.beginPath();
      rings(m.walls);
      g.strokeStyle = "#262626";
      g.lineWidth = 2;
      g.stroke();
    }
    g.restore();
  }
  function drawPath(g, X, Y, from, to, last) {
    g.beginPath();
    g.moveTo(sx(X[from]), sy(Y[from]));
    for (var i = from + 1; i <= to; i++) g.lineTo(sx(X[i]), sy(Y[i]));
    if (last) g.lineTo(sx(last[0]), sy(last[1]));
    g.stroke();
  }
  function drawTop() {
    var g = top.getContext("2d");
    g.setTransform(size.dpr, 0, 0, size.dpr, 0, 0);
    g.clearRect(0, 0, size.w, size.h);
    var P = poses();
    if (cam.follow) { cam.x = P[0][0]; cam.y = P[0][1]; }
    drawGrid(g);
    drawMap(g);
    if (spec.reference) {
      g.save();
      g.strokeStyle = "#222";
      g.lineWidth = 1.5;
      g.setLineDash([6, 4]);
      drawPath(g, spec.reference.x, spec.reference.y, 0, spec.reference.x.length - 1, null);
      g.restore();
    }
    var i = current.i;
    spec.bodies.forEach(function (b, k) {
      var X = col[b.x], Y = col[b.y];
      g.save();
      g.strokeStyle = b.color;
      g.globalAlpha = 0.3;
      g.lineWidth = 1;
      g.setLineDash([4, 4]);
      drawPath(g, X, Y, Math.min(i + 1, N - 1), N - 1, null);   // still to come
      g.restore();
      g.save();
      g.strokeStyle = b.color;
      g.lineWidth = 1.8;
      drawPath(g, X, Y, 0, i, P[k]);                           // travelled so far
      g.restore();
    });
    spec.hitches.forEach(function (hc, j) {
      var f = P[j], r = P[j + 1];
      var qx = f[0] - hc.b_front * Math.cos(f[2]), qy = f[1] - hc.b_front * Math.sin(f[2]);
      if (spec.hitchLimit !== null) {
        var a = value(hc.angle), lim = spec.hitchLimit, rad = 0.7 * hc.b_rear * cam.s;
        var back = -(f[2] + Math.PI);                           // screen y is down
        g.save();
        g.fillStyle = Math.abs(a) > lim ? "rgba(209,73,91,0.35)" : "rgba(42,157,143,0.18)";
        g.beginPath();
        g.moveTo(sx(qx), sy(qy));
        g.arc(sx(qx), sy(qy), rad, back - lim, back + lim);
        g.closePath();
        g.fill();
        g.restore();
      }
      g.strokeStyle = "#333";
      g.lineWidth = 2.2;
      g.beginPath();
      g.moveTo(sx(f[0]), sy(f[1]));
      g.lineTo(sx(qx), sy(qy));
      g.lineTo(sx(r[0]), sy(r[1]));
      g.stroke();
      g.fillStyle = "#fff";
      g.beginPath();
      g.arc(sx(qx), sy(qy), 4, 0, 2 * Math.PI);
      g.fill();
      g.stroke();
    });
    spec.bodies.forEach(function (b, k) {
      var x = P[k][0], y = P[k][1], h = P[k][2];
      g.lineWidth = 1.4;
      poly(g, b.hull, x, y, h);
      g.closePath();
      g.globalAlpha = 0.25;
      g.fillStyle = b.color;
      g.fill();
      g.globalAlpha = 1;
      g.strokeStyle = b.color;
      g.stroke();
      b.wheels.forEach(function (w) {
        poly(g, w, x, y, h);
        g.closePath();
        g.fillStyle = "#333";
        g.fill();
      });
      g.strokeStyle = "#ddd";
      g.lineWidth = 1;
      b.stripes.forEach(function (s) { poly(g, s, x, y, h); g.stroke(); });
      g.fillStyle = b.color;
      g.beginPath();
      g.arc(sx(x), sy(y), 3, 0, 2 * Math.PI);
      g.fill();
    });
    g.fillStyle = "#222";
    g.font = "12px sans-serif";
    g.fillText("t = " + current.t.toFixed(3) + " s", 8, 16);
  }

  // ---- time plots -----------------------------------------------------------------------------
  var plots = [];
  function groupsOf() {
    var order = [], groups = Object.create(null);
    rowNames.forEach(function (n) {
      if (!chosen[n] || col[n] === undefined) return;
      var u = spec.units[n] || "";
      var key = u || "(no unit)";
      if (!groups[key]) { groups[key] = []; order.push(key); }
      groups[key].push(n);
    });
    return order.map(function (k) { return { unit: k, names: groups[k] }; });
  }
  function buildPlots() {
    plotsBox.textContent = "";
    plots = groupsOf().map(function (gr) {
      var canvas = el("canvas", { "class": "mt-plot", "data-unit": gr.unit }, plotsBox);
      var lo = Infinity, hi = -Infinity;
      gr.names.forEach(function (n) {
        var a = col[n];
        for (var i = 0; i < N; i++) { if (a[i] < lo) lo = a[i]; if (a[i] > hi) hi = a[i]; }
      });
      var limited = spec.hitchLimit !== null && gr.names.some(function (n) {
        return spec.hitchAngles.indexOf(n) >= 0;
      });
      if (limited) { lo = Math.min(lo, -spec.hitchLimit); hi = Math.max(hi, spec.hitchLimit); }
      if (!(hi > lo)) { lo -= 1; hi += 1; }
      var pad = 0.06 * (hi - lo);
      return { canvas: canvas, names: gr.names, unit: gr.unit, lo: lo - pad, hi: hi + pad,
        limited: limited, cache: null };
    });
    resize();
  }
  var M = { l: 56, r: 12, t: 20, b: 22 };
  function px(p, t) { return M.l + (N < 2 ? 0 : (t - t0) / (t1 - t0)) * (p.w - M.l - M.r); }
  function py(p, v) { return M.t + (p.hi - v) / (p.hi - p.lo) * (p.h - M.t - M.b); }
  // the time axis of plot p: a grid line at each tick, its number where it does not run into
  // the axis label "t [s]" at the right end (measured with the context g's font)
  function timeAxis(p, g) {
    var text = "t [s]", w = g.measureText(text).width;
    var label = { text: text, x: p.w - M.r - w, w: w };
    var ts = niceStep(Math.max(t1 - t0, 1e-9) / 8), ticks = [], k;
    for (k = Math.ceil(t0 / ts) * ts; k <= t1; k += ts) {
      var s = Number(k.toPrecision(4)).toString(), x = px(p, k) - 6;
      var sw = g.measureText(s).width, fits = x + sw <= label.x - 6;
      ticks.push({ t: k, text: fits ? s : null, x: x, w: fits ? sw : 0 });
    }
    return { ticks: ticks, label: label };
  }
  function paintPlot(p) {
    var off = document.createElement("canvas");
    off.width = p.w * size.dpr; off.height = p.h * size.dpr;
    var g = off.getContext("2d");
    g.setTransform(size.dpr, 0, 0, size.dpr, 0, 0);
    g.fillStyle = "#fff"; g.fillRect(0, 0, p.w, p.h);
    g.strokeStyle = "#ddd"; g.fillStyle = "#555"; g.font = "10px sans-serif"; g.lineWidth = 1;
    var step = niceStep((p.hi - p.lo) / 4), k;
    g.beginPath();
    for (k = Math.ceil(p.lo / step) * step; k <= p.hi; k += step) {
      g.moveTo(M.l, py(p, k)); g.lineTo(p.w - M.r, py(p, k));
      g.fillText(Number(k.toPrecision(3)).toString(), 4, py(p, k) + 3);
    }
    var axis = timeAxis(p, g);
    axis.ticks.forEach(function (tick) {
      g.moveTo(px(p, tick.t), M.t); g.lineTo(px(p, tick.t), p.h - M.b);
      if (tick.text !== null) g.fillText(tick.text, tick.x, p.h - 8);
    });
    g.stroke();
    g.fillText(axis.label.text, axis.label.x, p.h - 8);
    if (p.limited) {
      g.save(); g.strokeStyle = "#d1495b"; g.setLineDash([5, 3]); g.beginPath();
      [-spec.hitchLimit, spec.hitchLimit].forEach(function (v) {
        g.moveTo(M.l, py(p, v)); g.lineTo(p.w - M.r, py(p, v));
      });
      g.stroke(); g.restore();
    }
    var legendX = M.l + 6;
    p.names.forEach(function (n, j) {
      var a = col[n], color = spec.palette[j % spec.palette.length];
      g.strokeStyle = color; g.lineWidth = 1.4; g.beginPath();
      for (var i = 0; i < N; i++) {
        if (i === 0) g.moveTo(px(p, T[i]), py(p, a[i])); else g.lineTo(px(p, T[i]), py(p, a[i]));
      }
      g.stroke();
      g.fillStyle = color;
      g.fillText(n, legendX, 13);
      legendX += g.measureText(n).width + 12;
    });
    g.fillStyle = "#555";
    g.fillText("[" + p.unit + "]", legendX, 13);
    p.cache = off;
  }
  function drawPlots() {
    plots.forEach(function (p) {
      var g = p.canvas.getContext("2d");
      g.setTransform(1, 0, 0, 1, 0, 0);
      g.drawImage(p.cache, 0, 0);
      g.setTransform(size.dpr, 0, 0, size.dpr, 0, 0);
      var x = px(p, current.t);
      g.strokeStyle = "#222"; g.lineWidth = 1; g.beginPath();
      g.moveTo(x, M.t); g.lineTo(x, p.h - M.b); g.stroke();
      p.names.forEach(function (n, j) {
        g.fillStyle = spec.palette[j % spec.palette.length];
        g.beginPath(); g.arc(x, py(p, value(n)), 3, 0, 2 * Math.PI); g.fill();
      });
    });
  }
  plotsBox.addEventListener("pointerdown", function (e) {
    if (!(e.target instanceof HTMLCanvasElement)) return;
    var r = e.target.getBoundingClientRect(), p = plots[0];
    if (!p || N < 2) return;
    var f = (e.clientX - r.left - M.l) / (r.width - M.l - M.r);
    pause();
    seek(t0 + Math.max(0, Math.min(1, f)) * (t1 - t0));
  });

  // ---- readout, layout, render --------------------------------------------------------------
  function fmt(v) {
    if (!isFinite(v)) return String(v);
    var a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(4) : v.toFixed(5);
  }
  function drawReadout() {
    var P = poses();
    rowNames.forEach(function (n) {
      var k = derived.indexOf(n);
      var v = k >= 0 ? P[k + 1][2] : value(n);
      cells[n].textContent = fmt(v);
      if (spec.hitchLimit !== null && spec.hitchAngles.indexOf(n) >= 0) {
        cells[n].parentNode.classList.toggle("mt-over", Math.abs(v) > spec.hitchLimit);
      }
    });
    clock.textContent = "t = " + current.t.toFixed(3) + " s / " + t1.toFixed(3) + " s";
  }
  function resize() {
    size.dpr = window.devicePixelRatio || 1;
    var r = view.getBoundingClientRect();
    var first = size.w === 10;
    size.w = Math.max(50, r.width); size.h = Math.max(50, r.height);
    top.width = Math.round(size.w * size.dpr); top.height = Math.round(size.h * size.dpr);
    top.style.width = size.w + "px"; top.style.height = size.h + "px";
    if (first || !cam.moved) fit();
    plots.forEach(function (p) {
      p.w = Math.max(100, plotsBox.clientWidth - 2); p.h = 150;
      p.canvas.width = Math.round(p.w * size.dpr); p.canvas.height = Math.round(p.h * size.dpr);
      p.canvas.style.width = p.w + "px"; p.canvas.style.height = p.h + "px";
      paintPlot(p);
    });
  }
  function render() {
    drawTop();
    drawPlots();
    drawReadout();
    slider.value = String(current.t);
    root.setAttribute("data-t", String(current.t));
  }

  // ---- time: seek, play ----------------------------------------------------------------------
  function seek(t) { setTime(Number(t)); render(); return current.t; }
  var playing = false, lastFrame = 0;
  function frame(now) {
    if (!playing) return;
    var dt = (now - lastFrame) / 1000;
    lastFrame = now;
    var t = current.t + dt * Number(speedSel.value);
    if (t >= t1) {
      if (loopBox.checked && t1 > t0) t = t0 + ((t - t0) % (t1 - t0));
      else { t = t1; playing = false; }
    }
    seek(t);
    playBtn.textContent = playing ? "❚❚ pause" : "▶ play";
    if (playing) requestAnimationFrame(frame);
  }
  function play() {
    if (playing || N < 2) return;
    if (current.t >= t1) seek(t0);
    playing = true;
    playBtn.textContent = "❚❚ pause";
    requestAnimationFrame(function (now) { lastFrame = now; requestAnimationFrame(frame); });
  }
  function pause() { playing = false; playBtn.textContent = "▶ play"; }
  playBtn.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.addEventListener("input", function () { pause(); seek(Number(slider.value)); });
  function sampleStep(dir) {
    var i = current.i;
    if (dir > 0) return T[Math.min(i + 1, N - 1)];
    return T[current.s > 0 ? i : Math.max(i - 1, 0)];
  }
  function speedStep(dir) {
    var k = speedSel.selectedIndex + dir;
    if (k >= 0 && k < speedSel.options.length) speedSel.selectedIndex = k;
  }
  document.addEventListener("keydown", function (e) {
    var tag = e.target && e.target.tagName;
    if (tag === "SELECT" || (tag === "INPUT" && e.target.type !== "range" &&
      e.target.type !== "checkbox")) return;
    var handled = true;
    switch (e.key) {
      case " ": if (playing) pause(); else play(); break;
      case "ArrowRight": pause(); seek(e.shiftKey ? current.t + 1 : sampleStep(1)); break;
      case "ArrowLeft": pause(); seek(e.shiftKey ? current.t - 1 : sampleStep(-1)); break;
      case "ArrowUp": speedStep(1); break;
      case "ArrowDown": speedStep(-1); break;
      case "Home": pause(); seek(t0); break;
      case "End": pause(); seek(t1); break;
      case "+": case "=": zoom(1.25); render(); break;
      case "-": zoom(0.8); render(); break;
      case "0": fit(); render(); break;
      default: handled = false;
    }
    if (handled) e.preventDefault();
  });

  // after a click, buttons and boxes give the focus back, so that space means play/pause
  root.addEventListener("click", function (e) {
    var target = e.target;
    if (target.tagName === "BUTTON" || (target.tagName === "INPUT" && target.type === "checkbox")) {
      target.blur();
    }
  });
  window.addEventListener("resize", function () { resize(); render(); });
  buildPlots();
  setTime(t0);
  render();
  window.mecatrail = {
    seek: seek,
    state: state,
    play: play,
    pause: pause,
    playing: function () { return playing; },
    project: function (x, y) { return [sx(x), sy(y)]; },   // world [m] -> canvas [CSS px]
    timeAxes: function () {   // each plot's time axis: ticks {t, text, x, w}, label [CSS px]
      return plots.map(function (p) {
        var g = p.canvas.getContext("2d");
        g.save(); g.font = "10px sans-serif";
        var axis = timeAxis(p, g);
        g.restore();
        return axis;
      });
    },
    scale: function () { return cam.s; },
    columns: names.slice(),
    range: [t0, t1],
    sampleInterval: dtMedian,
    ready: true,
    readyAt: performance.now()   // ms after navigation start: when the page is interactive
  };
  root.setAttribute("data-ready", "true");
})();
