"use strict";
// The formshift player. Everything it shows comes from the scene in this page: the
// header (JSON) and the positions and speeds at the sample instants (base64 float32).
// Between samples, positions and speeds are interpolated linearly.
(function () {
  const errors = [];
  window.addEventListener("error", (e) => errors.push(String(e.message || e)));
  window.addEventListener("securitypolicyviolation", (e) => errors.push("blocked: " + e.blockedURI));

  const scene = JSON.parse(document.getElementById("scene").textContent);
  function decode(id) {
    const bin = atob(document.getElementById(id).textContent);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }
  const P = decode("positions");
  const V = decode("speeds");
  const n = scene.agents, D = scene.dimension, times = scene.times, M = times.length, T = scene.duration;
  const R = scene.radius, report = scene.report, series = scene.series;
  const frame = T / (M - 1);
  const lo = [0, 1, 2].map((c) => (c < D ? scene.bounds[0][c] : 0));
  const hi = [0, 1, 2].map((c) => (c < D ? scene.bounds[1][c] : 0));
  const centre = [0, 1, 2].map((c) => 0.5 * (lo[c] + hi[c]));

  // ---- numbers -------------------------------------------------------------------
  function fmt(x, digits) {
    if (x === null || x === undefined || !isFinite(x)) return "—";
    const a = Math.abs(x);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return x.toExponential((digits || 4) - 1);
    return Number(x.toPrecision(digits || 4)).toString();
  }
  function niceStep(span, count) {
    const raw = span / Math.max(1, count);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  function point(k) {
    const s = [];
    for (let c = 0; c < D; c++) s.push(fmt(cur[k * D + c], 5));
    return "(" + s.join(", ") + ")";
  }
  function samplePoint(i, k) {
    const s = [];
    for (let c = 0; c < D; c++) s.push(fmt(P[(i * n + k) * D + c], 5));
    return "(" + s.join(", ") + ")";
  }

  // ---- time ----------------------------------------------------------------------
  let t = 0, playing = false, rate = 1, lastTick = null;
  const cur = new Float64Array(n * D), curSpeed = new Float64Array(n);
  function segment(time) {
    if (!(time > times[0])) return [0, 0];
    if (time >= times[M - 1]) return [M - 2, 1];
    let a = 0, b = M - 1;
    while (b - a > 1) {
      const mid = (a + b) >> 1;
      if (times[mid] <= time) a = mid; else b = mid;
    }
    return [a, (time - times[a]) / (times[a + 1] - times[a])];
  }
  function interpolate() {
    const [i, w] = segment(t);
    const a = i * n * D, b = a + n * D;
    for (let k = 0; k < n * D; k++) cur[k] = P[a + k] + (P[b + k] - P[a + k]) * w;
    const sa = i * n, sb = sa + n;
    for (let k = 0; k < n; k++) curSpeed[k] = V[sa + k] + (V[sb + k] - V[sa + k]) * w;
  }

  // The closest pair at the current positions: a sweep along an oblique axis (so that
  // grids do not put whole rows at one place on it), exact.
  const order = new Int32Array(n).map((_, k) => k);
  const key = new Float64Array(n);
  const axis = D === 3 ? [0.8017837, 0.5345225, 0.2672612] : [0.8320503, 0.5547002, 0];
  function closestPair() {
    if (n < 2) return null;
    for (let k = 0; k < n; k++) {
      let s = 0;
      for (let c = 0; c < D; c++) s += axis[c] * cur[k * D + c];
      key[k] = s;
    }
    order.sort((a, b) => key[a] - key[b]);
    let best = Infinity, bi = 0, bj = 1;
    for (let a = 0; a < n; a++) {
      const i = order[a];
      for (let b = a + 1; b < n; b++) {
        const j = order[b];
        if (key[j] - key[i] >= best) break;
        let d2 = 0;
        for (let c = 0; c < D; c++) {
          const e = cur[i * D + c] - cur[j * D + c];
          d2 += e * e;
        }
        const d = Math.sqrt(d2);
        if (d < best) { best = d; bi = Math.min(i, j); bj = Math.max(i, j); }
      }
    }
    return { i: bi, j: bj, distance: best };
  }

  // ---- view ----------------------------------------------------------------------
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const presets = { top: [-Math.PI / 2, Math.PI / 2], front: [-Math.PI / 2, 0], side: [0, 0] };
  const cam = { mode: D === 3 ? "3d" : "top", az: -Math.PI / 3, el: Math.PI / 6, zoom: 1, panX: 0, panY: 0 };
  let W = 0, H = 0, dpr = 1, scale = 1, basis = null, staticLayer = null;
  let showTrails = n <= 2000, showPaths = n <= 200;
  const sx = new Float64Array(n), sy = new Float64Array(n), depth = new Float64Array(n);

  function angles() {
    return cam.mode === "3d" ? [cam.az, cam.el] : presets[cam.mode];
  }
  function updateBasis() {
    const [az, el] = angles();
    const r = [-Math.sin(az), Math.cos(az), 0];
    const u = [-Math.sin(el) * Math.cos(az), -Math.sin(el) * Math.sin(az), Math.cos(el)];
    const d = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
    // Round the presets' axes to exact 0 and ±1.
    const clean = (v) => v.map((x) => (Math.abs(x) < 1e-12 ? 0 : Math.abs(Math.abs(x) - 1) < 1e-12 ? Math.sign(x) : x));
    basis = { r: clean(r), u: clean(u), d: clean(d) };
    let spanX = 0, spanY = 0;
    for (let c = 0; c < 3; c++) {
      spanX += Math.abs(basis.r[c]) * (hi[c] - lo[c]);
      spanY += Math.abs(basis.u[c]) * (hi[c] - lo[c]);
    }
    const pad = 46;
    const fit = Math.min((W - 2 * pad) / Math.max(spanX, 1e-9), (H - 2 * pad) / Math.max(spanY, 1e-9));
    scale = Math.max(fit, 1e-12) * cam.zoom;
  }
  function project(x, y, z) {
    const q0 = x - centre[0], q1 = y - centre[1], q2 = z - centre[2];
    const b = basis;
    return [
      W / 2 + cam.panX + scale * (q0 * b.r[0] + q1 * b.r[1] + q2 * b.r[2]),
      H / 2 + cam.panY - scale * (q0 * b.u[0] + q1 * b.u[1] + q2 * b.u[2]),
      q0 * b.d[0] + q1 * b.d[1] + q2 * b.d[2],
    ];
  }
  function projectAt(arr, k) {
    return project(arr[k * D], arr[k * D + 1], D === 3 ? arr[k * D + 2] : 0);
  }
  // Which world axis runs along the screen's x and y in an axis-aligned view (else -1).
  function alignedAxes() {
    const h = basis.r.findIndex((x) => Math.abs(x) === 1);
    const v = basis.u.findIndex((x) => Math.abs(x) === 1);
    return h >= 0 && v >= 0 ? [h, v] : null;
  }

  const hueOf = (k) => (k * 137.507764) % 360;
  const BUCKETS = 36;
  const bucketOf = (k) => Math.round(hueOf(k) / (360 / BUCKETS)) % BUCKETS;
  const bucketColour = (b) => "hsl(" + (b * 360 / BUCKETS).toFixed(1) + ",72%,44%)";
  const buckets = Array.from({ length: BUCKETS }, () => []);
  for (let k = 0; k < n; k++) buckets[bucketOf(k)].push(k);
  const names = ["x", "y", "z"];

  function resize() {
    dpr = window.devicePixelRatio || 1;
    W = canvas.clientWidth;
    H = canvas.clientHeight;
    canvas.width = Math.round(W * dpr);
    canvas.height = Math.round(H * dpr);
    staticLayer = null;
    for (const c of charts) c.layer = null;
  }

  function drawAxesAligned(g, h, v) {
    const sh = basis.r[h], sv = basis.u[v];
    // World coordinate along an axis at a screen position.
    const worldH = (px) => centre[h] + ((px - W / 2 - cam.panX) / scale) * sh;
    const worldV = (py) => centre[v] - ((py - H / 2 - cam.panY) / scale) * sv;
    const [h0, h1] = [worldH(0), worldH(W)].sort((a, b) => a - b);
    const [v0, v1] = [worldV(H), worldV(0)].sort((a, b) => a - b);
    const stepH = niceStep(h1 - h0, W / 90), stepV = niceStep(v1 - v0, H / 60);
    g.lineWidth = 1;
    g.font = "11px system-ui, sans-serif";
    g.fillStyle = "#555";
    g.strokeStyle = "#ececf2";
    g.beginPath();
    for (let x = Math.ceil(h0 / stepH) * stepH; x <= h1; x += stepH) {
      const px = W / 2 + cam.panX + (x - centre[h]) * scale * sh;
      g.moveTo(px, 0); g.lineTo(px, H);
    }
    for (let y = Math.ceil(v0 / stepV) * stepV; y <= v1; y += stepV) {
      const py = H / 2 + cam.panY - (y - centre[v]) * scale * sv;
      g.moveTo(0, py); g.lineTo(W, py);
    }
    g.stroke();
    g.textAlign = "center";
    for (let x = Math.ceil(h0 / stepH) * stepH; x <= h1; x += stepH) {
      const px = W / 2 + cam.panX + (x - centre[h]) * scale * sh;
      g.fillText(fmt(Math.abs(x) < stepH * 1e-9 ? 0 : x), px, H - 5);
    }
    g.textAlign = "left";
    for (let y = Math.ceil(v0 / stepV) * stepV; y <= v1; y += stepV) {
      const py = H / 2 + cam.panY - (y - centre[v]) * scale * sv;
      g.fillText(fmt(Math.abs(y) < stepV * 1e-9 ? 0 : y), 4, py - 3);
    }
    g.font = "12px system-ui, sans-serif";
    g.fillStyle = "#333";
    g.textAlign = "right";
    g.fillText(names[h] + " [m] →", W - 8, H - 18);
    g.textAlign = "left";
    g.fillText("↑ " + names[v] + " [m]", 4, 14);
  }

  function drawAxes3d(g) {
    // A floor grid at the lowest z, numbered along two edges, and a z axis at a corner.
    const step = niceStep(Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 8);
    const start = (c) => Math.ceil(lo[c] / step) * step;
    g.lineWidth = 1;
    g.strokeStyle = "#e4e4ee";
    g.beginPath();
    for (let x = start(0); x <= hi[0] + 1e-9 * step; x += step) {
      const a = project(x, lo[1], lo[2]), b = project(x, hi[1], lo[2]);
      g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]);
    }
    for (let y = start(1); y <= hi[1] + 1e-9 * step; y += step) {
      const a = project(lo[0], y, lo[2]), b = project(hi[0], y, lo[2]);
      g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]);
    }
    g.stroke();
    g.strokeStyle = "#667";
    g.beginPath();
    const o = project(lo[0], lo[1], lo[2]);
    for (const p of [project(hi[0], lo[1], lo[2]), project(lo[0], hi[1], lo[2]), project(lo[0], lo[1], hi[2])]) {
      g.moveTo(o[0], o[1]); g.lineTo(p[0], p[1]);
    }
    g.stroke();
    g.fillStyle = "#555";
    g.font = "11px system-ui, sans-serif";
    g.textAlign = "center";
    const label = (c, value) => {
      const w = [lo[0], lo[1], lo[2]];
      w[c] = value;
      const p = project(w[0], w[1], w[2]);
      g.fillText(fmt(Math.abs(value) < step * 1e-9 ? 0 : value), p[0] + (c === 2 ? -16 : 0), p[1] + (c === 2 ? 4 : 14));
    };
    for (let c = 0; c < 3; c++) {
      for (let x = start(c); x <= hi[c] + 1e-9 * step; x += step) label(c, x);
      const w = [lo[0], lo[1], lo[2]];
      w[c] = hi[c] + 0.08 * step;
      const p = project(w[0], w[1], w[2]);
      g.font = "12px system-ui, sans-serif";
      g.fillStyle = "#333";
      g.fillText(names[c] + " [m]", p[0], p[1] - 4);
      g.font = "11px system-ui, sans-serif";
      g.fillStyle = "#555";
    }
  }

  function drawScaleBar(g) {
    const length = niceStep(120 / scale, 1);
    const px = length * scale, x1 = W - 16, y = H - 34;
    g.strokeStyle = "#222";
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(x1 - px, y); g.lineTo(x1, y);
    g.moveTo(x1 - px, y - 4); g.lineTo(x1 - px, y + 4);
    g.moveTo(x1, y - 4); g.lineTo(x1, y + 4);
    g.stroke();
    g.fillStyle = "#222";
    g.font = "11px system-ui, sans-serif";
    g.textAlign = "center";
    g.fillText(fmt(length) + " m", x1 - px / 2, y - 6);
  }

  function ring(g, pts) {
    pts.forEach((p, i) => (i === 0 ? g.moveTo(p[0], p[1]) : g.lineTo(p[0], p[1])));
    g.closePath();
  }
  function circlePoints(cx, cy, r, z) {
    const pts = [];
    for (let i = 0; i < 48; i++) {
      const a = (2 * Math.PI * i) / 48;
      pts.push(project(cx + r * Math.cos(a), cy + r * Math.sin(a), z));
    }
    return pts;
  }
  function drawObstacles(g) {
    g.fillStyle = "rgba(90,90,110,0.22)";
    g.strokeStyle = "rgba(60,60,80,0.8)";
    g.lineWidth = 1;
    const z0 = lo[2], z1 = hi[2];
    const prism = (base) => {
      const bottom = base.map((p) => project(p[0], p[1], z0));
      const top = base.map((p) => project(p[0], p[1], z1));
      for (const r of D === 3 ? [bottom, top] : [bottom]) {
        g.beginPath(); ring(g, r); g.fill(); g.stroke();
      }
      if (D === 3 && base.length <= 64) {
        g.beginPath();
        bottom.forEach((p, i) => { g.moveTo(p[0], p[1]); g.lineTo(top[i][0], top[i][1]); });
        g.stroke();
      }
    };
    for (const o of scene.obstacles) {
      if (o.kind === "polygon") prism(o.points);
      else if (o.kind === "disc") {
        const base = [];
        for (let i = 0; i < 48; i++) {
          const a = (2 * Math.PI * i) / 48;
          base.push([o.center[0] + o.radius * Math.cos(a), o.center[1] + o.radius * Math.sin(a)]);
        }
        const bottom = base.map((p) => project(p[0], p[1], z0));
        const top = base.map((p) => project(p[0], p[1], z1));
        g.beginPath(); ring(g, bottom); g.fill(); g.stroke();
        if (D === 3) {
          g.beginPath(); ring(g, top); g.fill(); g.stroke();
          g.beginPath();
          for (let i = 0; i < 48; i += 6) { g.moveTo(bottom[i][0], bottom[i][1]); g.lineTo(top[i][0], top[i][1]); }
          g.stroke();
        }
      } else if (o.kind === "ball") {
        const c = project(o.center[0], o.center[1], D === 3 ? o.center[2] : 0);
        g.beginPath(); g.arc(c[0], c[1], o.radius * scale, 0, 2 * Math.PI); g.fill(); g.stroke();
      } else if (o.kind === "box") {
        const a = o.min, b = o.max;
        const corner = (i) => project(i & 1 ? b[0] : a[0], i & 2 ? b[1] : a[1], D === 3 ? (i & 4 ? b[2] : a[2]) : 0);
        const faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]];
        for (const f of faces) { g.beginPath(); ring(g, f.map(corner)); g.fill(); g.stroke(); }
      }
    }
  }
  function drawGroupOutlines(g) {
    // The group's box and disc are known from above: drawn in the top view only.
    if (D === 3 && cam.mode !== "top") return;
    g.setLineDash([5, 4]);
    g.strokeStyle = "rgba(40,60,160,0.7)";
    g.lineWidth = 1.2;
    for (const r of scene.rings) { g.beginPath(); ring(g, r.map((p) => project(p[0], p[1], centre[2]))); g.stroke(); }
    for (const [c, r] of scene.discs) {
      g.beginPath(); ring(g, circlePoints(c[0], c[1], r, centre[2])); g.stroke();
    }
    if (scene.discs.length > 1) {
      g.beginPath();
      scene.discs.forEach(([c], i) => {
        const p = project(c[0], c[1], centre[2]);
        if (i === 0) g.moveTo(p[0], p[1]); else g.lineTo(p[0], p[1]);
      });
      g.stroke();
    }
    g.setLineDash([]);
  }
  function agentRadius() {
    return Math.max(R * scale, n > 3000 ? 1.6 : 2.8);
  }
  function drawStartsAndGoals(g) {
    const r = Math.max(agentRadius(), 2.5);
    g.lineWidth = 1;
    for (let b = 0; b < BUCKETS; b++) {
      if (!buckets[b].length) continue;
      g.strokeStyle = bucketColour(b);
      g.beginPath();
      for (const k of buckets[b]) {
        const s = project(P[k * D], P[k * D + 1], D === 3 ? P[k * D + 2] : 0);
        g.moveTo(s[0] + r, s[1]);
        g.arc(s[0], s[1], r, 0, 2 * Math.PI);
        const e = (M - 1) * n + k;
        const f = project(P[e * D], P[e * D + 1], D === 3 ? P[e * D + 2] : 0);
        g.rect(f[0] - r, f[1] - r, 2 * r, 2 * r);
      }
      g.stroke();
    }
  }
  function drawPaths(g) {
    g.lineWidth = 1;
    g.globalAlpha = 0.35;
    for (let b = 0; b < BUCKETS; b++) {
      if (!buckets[b].length) continue;
      g.strokeStyle = bucketColour(b);
      g.beginPath();
      for (const k of buckets[b]) {
        for (let i = 0; i < M; i++) {
          const e = (i * n + k) * D;
          const s = project(P[e], P[e + 1], D === 3 ? P[e + 2] : 0);
          if (i === 0) g.moveTo(s[0], s[1]); else g.lineTo(s[0], s[1]);
        }
      }
      g.stroke();
    }
    g.globalAlpha = 1;
  }
  function buildStatic() {
    const layer = document.createElement("canvas");
    layer.width = canvas.width;
    layer.height = canvas.height;
    const g = layer.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = "#fff";
    g.fillRect(0, 0, W, H);
    const aligned = alignedAxes();
    if (aligned) drawAxesAligned(g, aligned[0], aligned[1]); else drawAxes3d(g);
    drawObstacles(g);
    drawGroupOutlines(g);
    if (showPaths) drawPaths(g);
    drawStartsAndGoals(g);
    drawScaleBar(g);
    staticLayer = layer;
  }

  let closest = null, selected = -1, hovered = -1;
  // Trails reach back 30 samples, fewer for many agents (about 60 000 segments a frame).
  const TRAIL = Math.max(2, Math.min(30, Math.floor(60000 / Math.max(1, n))));
  function drawTrails(g) {
    const [i] = segment(t);
    const first = Math.max(0, i - TRAIL);
    g.lineWidth = 1.5;
    g.globalAlpha = 0.7;
    for (let b = 0; b < BUCKETS; b++) {
      if (!buckets[b].length) continue;
      g.strokeStyle = bucketColour(b);
      g.beginPath();
      for (const k of buckets[b]) {
        for (let s = first; s <= i; s++) {
          const e = (s * n + k) * D;
          const p = project(P[e], P[e + 1], D === 3 ? P[e + 2] : 0);
          if (s === first) g.moveTo(p[0], p[1]); else g.lineTo(p[0], p[1]);
        }
        g.lineTo(sx[k], sy[k]);
      }
      g.stroke();
    }
    g.globalAlpha = 1;
  }
  function drawAgents(g) {
    const r = agentRadius();
    if (D === 3 && n <= 2000) {
      // Far agents first, so that near ones are drawn over them.
      const byDepth = Array.from(order).sort((a, b) => depth[a] - depth[b]);
      for (const k of byDepth) {
        g.fillStyle = bucketColour(bucketOf(k));
        g.beginPath(); g.arc(sx[k], sy[k], r, 0, 2 * Math.PI); g.fill();
      }
    } else if (r < 2.5) {
      // Discs of a pixel or two look like squares: squares are much cheaper to fill.
      for (let b = 0; b < BUCKETS; b++) {
        if (!buckets[b].length) continue;
        g.fillStyle = bucketColour(b);
        for (const k of buckets[b]) g.fillRect(sx[k] - r, sy[k] - r, 2 * r, 2 * r);
      }
    } else {
      for (let b = 0; b < BUCKETS; b++) {
        if (!buckets[b].length) continue;
        g.fillStyle = bucketColour(b);
        g.beginPath();
        for (const k of buckets[b]) { g.moveTo(sx[k] + r, sy[k]); g.arc(sx[k], sy[k], r, 0, 2 * Math.PI); }
        g.fill();
      }
    }
  }
  // The closest pair's line and distance, under the agents (so that no agent is
  // hidden by them); the rings round the pair go over.
  function drawClosestLine(g) {
    if (!closest) return;
    const { i, j, distance } = closest;
    g.strokeStyle = "#d00020";
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(sx[i], sy[i]); g.lineTo(sx[j], sy[j]); g.stroke();
    g.font = "12px system-ui, sans-serif";
    g.textAlign = "left";
    g.lineWidth = 3;
    g.strokeStyle = "rgba(255,255,255,0.85)";
    const lx = 0.5 * (sx[i] + sx[j]) + 6, ly = 0.5 * (sy[i] + sy[j]) - 6;
    g.strokeText(fmt(distance) + " m", lx, ly);
    g.fillStyle = "#d00020";
    g.fillText(fmt(distance) + " m", lx, ly);
  }
  function drawClosestRings(g) {
    const box = document.getElementById("closest");
    if (!closest) { box.textContent = n < 2 ? "one agent" : ""; return; }
    const { i, j, distance } = closest;
    g.strokeStyle = "#d00020";
    g.lineWidth = 2;
    const r = agentRadius() + 3;
    for (const k of [i, j]) { g.beginPath(); g.arc(sx[k], sy[k], r, 0, 2 * Math.PI); g.stroke(); }
    box.textContent = "closest pair now: agents " + i + " and " + j + ", " + fmt(distance, 5) + " m apart" +
      (R > 0 ? " (2 × radius = " + fmt(2 * R) + " m)" : "");
  }
  // The agent under the pointer (or clicked): its index, position, speed, start and goal.
  function updateTip() {
    const k = selected >= 0 ? selected : hovered;
    const tip = document.getElementById("tip");
    if (k < 0) { tip.hidden = true; return; }
    tip.hidden = false;
    tip.textContent = "agent " + k + "\nposition " + point(k) + " m\nspeed    " + fmt(curSpeed[k]) + " m/s\nstart    " +
      samplePoint(0, k) + "\ngoal     " + samplePoint(M - 1, k) + " (where it ends)";
    tip.style.left = Math.min(sx[k] + 14, W - 260) + "px";
    tip.style.top = Math.max(sy[k] - 20, 4) + "px";
  }
  function drawSelected(g) {
    const k = selected >= 0 ? selected : hovered;
    if (k >= 0) {
      g.strokeStyle = "#000";
      g.lineWidth = 1.5;
      g.beginPath(); g.arc(sx[k], sy[k], agentRadius() + 5, 0, 2 * Math.PI); g.stroke();
    }
    updateTip();
  }

  function draw() {
    interpolate();
    updateBasis();
    if (!staticLayer) buildStatic();
    for (let k = 0; k < n; k++) {
      const p = projectAt(cur, k);
      sx[k] = p[0]; sy[k] = p[1]; depth[k] = p[2];
    }
    closest = closestPair();
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(staticLayer, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (showTrails) drawTrails(ctx);
    drawClosestLine(ctx);
    drawAgents(ctx);
    drawClosestRings(ctx);
    drawSelected(ctx);
    for (const c of charts) drawChart(c);
    document.getElementById("clock").textContent = "t = " + t.toFixed(3) + " s / " + fmt(T) + " s";
    const slider = document.getElementById("slider");
    if (document.activeElement !== slider) slider.value = String(Math.round((t / T) * 1000));
    document.getElementById("play").textContent = playing ? "▮▮" : "▶";
  }

  let pending = false;
  function requestDraw() {
    if (!pending) { pending = true; requestAnimationFrame(tick); }
  }
  // Playing moves time on by the real time between frames times the rate, and stops
  // at the end.
  function advance(ms) {
    if (!playing) return;
    t = Math.min(T, t + (ms / 1000) * rate);
    if (t >= T) { playing = false; lastTick = null; }
  }
  function tick(now) {
    pending = false;
    if (playing) {
      if (lastTick !== null) advance(now - lastTick);
      lastTick = playing ? now : null;
    }
    draw();
    if (playing) requestDraw();
  }
  function seek(time) {
    t = Math.min(T, Math.max(0, Number(time) || 0));
    draw();
  }

  // ---- charts --------------------------------------------------------------------
  const charts = [];
  function addChart(title, values, threshold, thresholdLabel, certified, unit) {
    if (!values) return;
    const el = document.createElement("canvas");
    document.getElementById("charts").appendChild(el);
    const chart = { el, title, values, threshold, thresholdLabel, certified, unit, layer: null };
    el.addEventListener("click", (e) => {
      const r = el.getBoundingClientRect();
      const x = (e.clientX - r.left - CHART_LEFT) / (r.width - CHART_LEFT - CHART_RIGHT);
      seek(Math.min(1, Math.max(0, x)) * T);
    });
    charts.push(chart);
  }
  const CHART_LEFT = 64, CHART_RIGHT = 14, CHART_TOP = 18, CHART_BOTTOM = 18;
  function chartGeometry(chart) {
    const w = chart.el.clientWidth, h = chart.el.clientHeight;
    const finite = chart.values.filter((v) => v !== null && isFinite(v));
    const extra = [chart.threshold, chart.certified && chart.certified.value].filter((v) => v !== null && v !== undefined && isFinite(v));
    let top = Math.max(...finite, ...extra, 0), bottom = Math.min(...finite, ...extra, 0);
    if (!(top > bottom)) top = bottom + 1;
    top += 0.06 * (top - bottom);
    return {
      w, h,
      x: (time) => CHART_LEFT + (time / T) * (w - CHART_LEFT - CHART_RIGHT),
      y: (v) => CHART_TOP + (1 - (v - bottom) / (top - bottom)) * (h - CHART_TOP - CHART_BOTTOM),
      top, bottom,
    };
  }
  function buildChart(chart) {
    const w = chart.el.clientWidth, h = chart.el.clientHeight;
    chart.el.width = Math.round(w * dpr);
    chart.el.height = Math.round(h * dpr);
    const layer = document.createElement("canvas");
    layer.width = chart.el.width;
    layer.height = chart.el.height;
    const g = layer.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const geo = chartGeometry(chart);
    g.fillStyle = "#fff";
    g.fillRect(0, 0, w, h);
    g.font = "11px system-ui, sans-serif";
    const stepV = niceStep(geo.top - geo.bottom, 3), stepT = niceStep(T, (w - CHART_LEFT) / 80);
    g.strokeStyle = "#eee";
    g.fillStyle = "#666";
    g.beginPath();
    g.textAlign = "right";
    for (let v = Math.ceil(geo.bottom / stepV) * stepV; v <= geo.top; v += stepV) {
      g.moveTo(CHART_LEFT, geo.y(v)); g.lineTo(w - CHART_RIGHT, geo.y(v));
      g.fillText(fmt(Math.abs(v) < stepV * 1e-9 ? 0 : v), CHART_LEFT - 4, geo.y(v) + 4);
    }
    g.textAlign = "center";
    for (let s = 0; s <= T + 1e-9 * stepT; s += stepT) {
      g.moveTo(geo.x(s), CHART_TOP); g.lineTo(geo.x(s), h - CHART_BOTTOM);
      g.fillText(fmt(s) + " s", geo.x(s), h - 5);
    }
    g.stroke();
    if (chart.threshold !== null && chart.threshold !== undefined && isFinite(chart.threshold)) {
      g.strokeStyle = "#d00020";
      g.setLineDash([6, 4]);
      g.beginPath(); g.moveTo(CHART_LEFT, geo.y(chart.threshold)); g.lineTo(w - CHART_RIGHT, geo.y(chart.threshold)); g.stroke();
      g.setLineDash([]);
      g.fillStyle = "#d00020";
      g.textAlign = "right";
      g.fillText(chart.thresholdLabel + " " + fmt(chart.threshold), w - CHART_RIGHT - 2, geo.y(chart.threshold) - 3);
    }
    g.strokeStyle = "#1f4fa8";
    g.lineWidth = 1.5;
    g.beginPath();
    chart.values.forEach((v, i) => {
      const y = geo.y(v === null || !isFinite(v) ? geo.top : v);
      if (i === 0) g.moveTo(geo.x(times[i]), y); else g.lineTo(geo.x(times[i]), y);
    });
    g.stroke();
    if (chart.certified) {
      const c = chart.certified;
      g.fillStyle = "#000";
      g.beginPath(); g.arc(geo.x(c.at), geo.y(c.value), 3.5, 0, 2 * Math.PI); g.fill();
    }
    g.fillStyle = "#222";
    g.textAlign = "left";
    g.font = "12px system-ui, sans-serif";
    g.fillText(chart.title + (chart.certified ? "   ● " + chart.certified.text : ""), CHART_LEFT, 13);
    chart.layer = layer;
  }
  function drawChart(chart) {
    if (!chart.layer) buildChart(chart);
    const g = chart.el.getContext("2d");
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.drawImage(chart.layer, 0, 0);
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const geo = chartGeometry(chart);
    const x = geo.x(t);
    g.strokeStyle = "#000";
    g.lineWidth = 1;
    g.beginPath(); g.moveTo(x, CHART_TOP - 2); g.lineTo(x, geo.h - CHART_BOTTOM); g.stroke();
    const [i, w] = segment(t);
    const a = chart.values[i], b = chart.values[i + 1];
    const v = w < 0.5 ? a : b;
    g.fillStyle = "#000";
    g.font = "11px ui-monospace, monospace";
    g.textAlign = x > geo.w - 150 ? "right" : "left";
    g.fillText(fmt(v, 5) + " " + chart.unit, x + (x > geo.w - 150 ? -5 : 5), CHART_TOP + 10);
  }

  // ---- page ----------------------------------------------------------------------
  function certifiedOf(value, at, text) {
    return value === null || value === undefined ? null : { value, at, text };
  }
  const rep = report || {};
  addChart("smallest distance between two agents [m]", series.separation, R > 0 ? 2 * R : null, "2 × radius",
    rep.separation ? certifiedOf(rep.separation.attained, rep.separation.at_t,
      "certified ≥ " + fmt(rep.separation.min, 5) + " m; " + fmt(rep.separation.attained, 5) + " m attained at t = " +
      fmt(rep.separation.at_t, 5) + " s by agents " + rep.separation.agents[0] + " and " + rep.separation.agents[1]) : null, "m");
  addChart("largest speed [m/s]", series.speed, scene.max_speed, "limit",
    rep.speed ? certifiedOf(rep.speed.attained, rep.speed.at_t, (rep.motion_basis === "certified" ? "certified ≤ " : "≤ ") +
      fmt(rep.speed.bound, 5) + " m/s; " + fmt(rep.speed.attained, 5) + " at t = " + fmt(rep.speed.at_t, 5) + " s, agent " + rep.speed.agent) : null, "m/s");
  addChart("largest acceleration [m/s²]", series.accel, scene.max_accel, "limit",
    rep.acceleration ? certifiedOf(rep.acceleration.attained, rep.acceleration.at_t, (rep.motion_basis === "certified" ? "certified ≤ " : "≤ ") +
      fmt(rep.acceleration.bound, 5) + " m/s²; " + fmt(rep.acceleration.attained, 5) + " at t = " + fmt(rep.acceleration.at_t, 5) +
      " s, agent " + rep.acceleration.agent) : null, "m/s²");
  addChart("smallest clearance to an obstacle [m]", series.clearance, scene.clearance, "required",
    rep.clearance ? certifiedOf(rep.clearance.attained, rep.clearance.at_t,
      "certified ≥ " + fmt(rep.clearance.min, 5) + " m; " + fmt(rep.clearance.attained, 5) + " m at t = " +
      fmt(rep.clearance.at_t, 5) + " s, agent " + rep.clearance.agent + ", obstacle " + rep.clearance.obstacle) : null, "m");

  function passed() {
    if (!report) return null;
    const sepOk = !report.separation || report.separation.min > 2 * report.radius;
    const clearOk = !report.clearance || report.clearance.min >= (report.required_clearance || 0);
    const goalOk = !report.goal || report.goal.reached;
    const limOk = !report.limits || (report.limits.speed_ok && report.limits.accel_ok);
    return sepOk && clearOk && goalOk && limOk;
  }
  document.getElementById("title").textContent = scene.name;
  {
    const parts = [n + (n === 1 ? " agent" : " agents"), D + "-D", "T = " + fmt(T) + " s", "radius " + fmt(R) + " m"];
    if (report && report.separation) parts.push("certified separation ≥ " + fmt(report.separation.min, 5) + " m");
    if (report) parts.push("speed ≤ " + fmt(report.speed.bound) + " m/s", "acceleration ≤ " + fmt(report.acceleration.bound) + " m/s²");
    if (scene.max_speed || scene.max_accel) parts.push("limits " + fmt(scene.max_speed) + " m/s, " + fmt(scene.max_accel) + " m/s²");
    const summary = document.getElementById("summary");
    summary.textContent = parts.join(" · ") + " · ";
    if (report && report.separation) {
      // A link to the instant of the certified closest approach.
      const go = document.createElement("a");
      go.href = "#";
      go.id = "closest-approach";
      go.textContent = "go to the closest approach (t = " + fmt(report.separation.at_t, 5) + " s)";
      go.addEventListener("click", (e) => { e.preventDefault(); pause(); seek(report.separation.at_t); });
      summary.appendChild(go);
      summary.appendChild(document.createTextNode(" · "));
    }
    const verdict = document.createElement("span");
    const ok = passed();
    verdict.className = ok === false ? "fail" : "pass";
    verdict.textContent = ok === null ? "not verified" : ok ? "verified: every check passed" : "verification FAILED";
    summary.appendChild(verdict);
  }
  document.getElementById("notes").textContent =
    "Source: " + scene.source + ". The page holds " + M + " samples, one every " + fmt(frame) + " s; between samples " +
    "positions and speeds are interpolated linearly. " +
    (scene.reduced ? "With " + n + " agents it holds fewer samples than the default 600, to stay small. " : "") +
    "Charts: the figures at the samples (speeds and accelerations: " + scene.basis + "); ● marks the verifier's " +
    "figure over continuous time. Start ○, goal □. Keys: space play/pause, ← → one frame (shift: ten), Home/End." +
    (D === 3 ? " Drag to orbit, shift-drag to pan, wheel to zoom." : " Drag to pan, wheel to zoom.");

  // ---- controls ------------------------------------------------------------------
  function play() {
    if (t >= T) t = 0;
    playing = true; lastTick = null; requestDraw();
  }
  function pause() { playing = false; lastTick = null; requestDraw(); }
  function setView(mode) {
    if (D === 2 || !(mode === "3d" || mode in presets)) return;
    cam.mode = mode; cam.zoom = 1; cam.panX = 0; cam.panY = 0;
    staticLayer = null;
    for (const b of document.querySelectorAll("#views button")) b.classList.toggle("on", b.dataset.mode === mode);
    requestDraw();
  }
  document.getElementById("play").addEventListener("click", () => (playing ? pause() : play()));
  document.getElementById("back").addEventListener("click", () => seek(t - frame));
  document.getElementById("forward").addEventListener("click", () => seek(t + frame));
  document.getElementById("slider").addEventListener("input", (e) => seek((Number(e.target.value) / 1000) * T));
  document.getElementById("rate").addEventListener("change", (e) => { rate = Number(e.target.value); });
  const trails = document.getElementById("trails"), paths = document.getElementById("paths");
  trails.addEventListener("change", () => { showTrails = trails.checked; requestDraw(); });
  paths.addEventListener("change", () => { showPaths = paths.checked; staticLayer = null; requestDraw(); });
  if (D === 3) {
    const views = document.getElementById("views");
    for (const [mode, label] of [["3d", "3-D"], ["top", "top"], ["front", "front"], ["side", "side"]]) {
      const b = document.createElement("button");
      b.textContent = label;
      b.dataset.mode = mode;
      b.addEventListener("click", () => setView(mode));
      views.appendChild(b);
    }
  }
  document.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "SELECT") return;
    const steps = e.shiftKey ? 10 : 1;
    if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
    else if (e.key === "ArrowRight") { e.preventDefault(); seek(t + steps * frame); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); seek(t - steps * frame); }
    else if (e.key === "Home") { e.preventDefault(); seek(0); }
    else if (e.key === "End") { e.preventDefault(); seek(T); }
  });
  function nearestAgent(x, y) {
    let best = -1, bestD = Math.max(8, agentRadius() + 3);
    for (let k = 0; k < n; k++) {
      const d = Math.hypot(sx[k] - x, sy[k] - y);
      if (d < bestD) { bestD = d; best = k; }
    }
    return best;
  }
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, moved: false, pan: e.shiftKey || e.button !== 0 || D === 2 }; });
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  window.addEventListener("mouseup", (e) => {
    if (drag && !drag.moved && e.target === canvas) {
      const r = canvas.getBoundingClientRect();
      selected = nearestAgent(e.clientX - r.left, e.clientY - r.top);
      updateTip();
      requestDraw();
    }
    drag = null;
  });
  window.addEventListener("mousemove", (e) => {
    const r = canvas.getBoundingClientRect();
    if (drag) {
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 2) drag.moved = true;
      if (!drag.moved) return;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) { cam.panX += dx; cam.panY += dy; }
      else {
        if (cam.mode !== "3d") { [cam.az, cam.el] = presets[cam.mode]; setView("3d"); }
        cam.az -= dx * 0.008;
        cam.el = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, cam.el + dy * 0.008));
      }
      staticLayer = null;
      requestDraw();
    } else if (e.target === canvas) {
      const k = nearestAgent(e.clientX - r.left, e.clientY - r.top);
      if (k !== hovered) { hovered = k; updateTip(); requestDraw(); }
    }
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = canvas.getBoundingClientRect();
    const mx = e.clientX - r.left - W / 2, my = e.clientY - r.top - H / 2;
    const f = Math.exp(-e.deltaY * 0.0015);
    // Keep the point under the cursor in place.
    cam.panX = mx - (mx - cam.panX) * f;
    cam.panY = my - (my - cam.panY) * f;
    cam.zoom *= f;
    staticLayer = null;
    requestDraw();
  }, { passive: false });
  window.addEventListener("resize", () => { resize(); requestDraw(); });

  // Start from the address's fragment: #t=12.5&view=front&trails=0&paths=1.
  const options = new URLSearchParams(location.hash.slice(1));
  if (options.has("trails")) showTrails = options.get("trails") !== "0";
  if (options.has("paths")) showPaths = options.get("paths") !== "0";
  trails.checked = showTrails;
  paths.checked = showPaths;
  if (options.has("view")) setView(options.get("view"));
  else if (D === 3) setView("3d");
  resize();
  seek(options.has("t") ? Number(options.get("t")) : 0);
  const loadMs = performance.now();

  function colourOf(k) {
    // hsl → rgb, as the canvas fills it.
    const h = (bucketOf(k) * 360) / BUCKETS / 360, s = 0.72, l = 0.44;
    const q = l < 0.5 ? l * (1 + s) : l + s - l * s, p = 2 * l - q;
    const f = (x) => {
      x = (x + 1) % 1;
      const v = x < 1 / 6 ? p + (q - p) * 6 * x : x < 1 / 2 ? q : x < 2 / 3 ? p + (q - p) * (2 / 3 - x) * 6 : p;
      return Math.round(v * 255);
    };
    return [f(h + 1 / 3), f(h), f(h - 1 / 3)];
  }

  // The page's state, for scripts and tests.
  window.formshift = {
    scene, errors, loadMs,
    time: () => t,
    seek, play, pause, setView,
    isPlaying: () => playing,
    setRate: (r) => { rate = Number(r); },
    setTrails: (on) => { showTrails = !!on; trails.checked = showTrails; requestDraw(); },
    setPaths: (on) => { showPaths = !!on; paths.checked = showPaths; staticLayer = null; requestDraw(); },
    positions: () => Array.from({ length: n }, (_, k) => Array.from(cur.subarray(k * D, k * D + D))),
    speeds: () => Array.from(curSpeed),
    screen: () => Array.from({ length: n }, (_, k) => [sx[k], sy[k]]),
    canvasRect: () => { const r = canvas.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; },
    agentRadius,
    closest: () => closest,
    colour: colourOf,
    charts: () => charts.map((c) => c.title),
    // Draws `frames` frames at successive times (one frame step apart) and gives the
    // mean milliseconds per frame: the cost of playing.
    // What one animation frame of `ms` milliseconds does while playing.
    advance: (ms) => { advance(ms); draw(); },
    // Draws `frames` frames at successive times (one frame step apart), each flushed to
    // pixels (a one-pixel read forces the canvas to raster), and gives the mean
    // milliseconds per frame: the cost of playing.
    frameCost: (frames) => {
      const start = performance.now();
      for (let f = 0; f < frames; f++) {
        t = (f * frame) % T;
        draw();
        ctx.getImageData(0, 0, 1, 1);
      }
      return (performance.now() - start) / frames;
    },
  };
})();
