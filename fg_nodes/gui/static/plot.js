// A small line plot on a canvas: time on x, several signals on y, legend, autoscaled axes.
"use strict";

const PLOT_COLORS = ["#1f6fb4", "#d1491d", "#2c9a3c", "#8b4ab8", "#b3891a", "#444"];

function niceTicks(lo, hi, n) {
  const span = hi - lo || 1;
  const raw = span / n;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= n) || raw;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) ticks.push(v);
  return ticks;
}

// series: {labels: [..], t: [..], v: [[..], ..]}; opts.window: seconds shown (from the last
// sample back), 0 or absent: everything. Sets canvas.dataset.points and .tmax for tests.
function drawPlot(canvas, series, opts) {
  const ctx = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height;
  const L = 52, R = 8, T = 8, B = 22;
  ctx.clearRect(0, 0, W, H);
  ctx.font = "11px system-ui, sans-serif";
  if (!series || !series.t || series.t.length === 0) {
    ctx.fillStyle = "#889";
    ctx.fillText("no data", W / 2 - 20, H / 2);
    canvas.dataset.points = "0";
    return;
  }
  const tmax = series.t[series.t.length - 1];
  const win = (opts && opts.window) || 0;
  let i0 = 0;
  if (win > 0) {
    while (i0 < series.t.length - 1 && series.t[i0] < tmax - win) i0++;
  }
  const t0 = win > 0 ? Math.max(series.t[0], tmax - win) : series.t[0];
  const t1 = tmax > t0 ? tmax : t0 + 1;
  let lo = Infinity, hi = -Infinity;
  for (let i = i0; i < series.t.length; i++) {
    for (const x of series.v[i]) { if (x < lo) lo = x; if (x > hi) hi = x; }
  }
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const pad = 0.05 * (hi - lo);
  lo -= pad; hi += pad;
  const X = (t) => L + (W - L - R) * (t - t0) / (t1 - t0);
  const Y = (v) => T + (H - T - B) * (1 - (v - lo) / (hi - lo));
  ctx.strokeStyle = "#e2e4ea"; ctx.fillStyle = "#556"; ctx.lineWidth = 1;
  for (const v of niceTicks(lo, hi, 5)) {
    ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(W - R, Y(v)); ctx.stroke();
    ctx.fillText(Math.abs(v) < 1e-12 ? "0" : v.toPrecision(3), 2, Y(v) + 4);
  }
  for (const t of niceTicks(t0, t1, 6)) {
    ctx.beginPath(); ctx.moveTo(X(t), T); ctx.lineTo(X(t), H - B); ctx.stroke();
    ctx.fillText(t.toFixed(1), X(t) - 8, H - 6);
  }
  const k = series.v[i0].length;
  for (let j = 0; j < k; j++) {
    ctx.strokeStyle = PLOT_COLORS[j % PLOT_COLORS.length];
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (let i = i0; i < series.t.length; i++) {
      const x = X(series.t[i]), y = Y(series.v[i][j]);
      if (i === i0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.stroke();
    const label = (series.labels && series.labels[j]) || `#${j}`;
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(label, L + 8 + j * 70, T + 12);
  }
  canvas.dataset.points = String(series.t.length - i0);
  canvas.dataset.tmax = String(tmax);
}
