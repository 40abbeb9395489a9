// Small log-scale line plots on a 2D canvas (paper Fig. 9: residual against
// iteration and against time). No dependencies; redrawn on resize.

const AXIS = '#9aa3ae';
const GRID = 'rgba(154, 163, 174, 0.18)';

/**
 * Draws one or more panels side by side.
 * @param {HTMLCanvasElement} canvas
 * @param {{ title: string, xLabel: string, series: { x: ArrayLike<number>, y: ArrayLike<number>, color: string, label: string }[] }[]} panels
 */
export function drawPlots(canvas, panels) {
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, canvas.clientWidth);
  const height = Math.max(1, canvas.clientHeight);
  canvas.width = Math.round(width * dpr);
  canvas.height = Math.round(height * dpr);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, width, height);
  ctx.font = '11px system-ui, sans-serif';
  const gap = 12;
  const w = (width - gap * (panels.length - 1)) / panels.length;
  panels.forEach((panel, i) => drawPanel(ctx, panel, i * (w + gap), 0, w, height));
}

function drawPanel(ctx, { title, xLabel, series }, left, top, width, height) {
  const pad = { l: 44, r: 8, t: 18, b: 30 };
  const x0 = left + pad.l, x1 = left + width - pad.r;
  const y0 = top + height - pad.b, y1 = top + pad.t;
  const points = series.flatMap((s) => Array.from(s.y, (y, i) => [s.x[i], y])).filter(([x, y]) => Number.isFinite(x) && y > 0);
  ctx.fillStyle = AXIS;
  ctx.textAlign = 'left';
  ctx.fillText(title, left + 4, top + 12);
  if (points.length === 0) {
    ctx.fillText('no data', x0 + 8, (y0 + y1) / 2);
    return;
  }
  const xmax = Math.max(...points.map((p) => p[0]), 1e-9);
  const xmin = Math.min(0, ...points.map((p) => p[0]));
  let lo = Math.floor(Math.log10(Math.min(...points.map((p) => p[1]))));
  let hi = Math.ceil(Math.log10(Math.max(...points.map((p) => p[1]))));
  if (hi === lo) hi += 1;
  const sx = (x) => x0 + ((x - xmin) / (xmax - xmin || 1)) * (x1 - x0);
  const sy = (y) => y0 - ((Math.log10(y) - lo) / (hi - lo)) * (y0 - y1);

  // Decades on the y axis, at most ~6 labels.
  const step = Math.max(1, Math.ceil((hi - lo) / 6));
  ctx.textAlign = 'right';
  for (let e = lo; e <= hi; e += step) {
    const y = sy(10 ** e);
    ctx.strokeStyle = GRID;
    ctx.beginPath();
    ctx.moveTo(x0, y);
    ctx.lineTo(x1, y);
    ctx.stroke();
    ctx.fillStyle = AXIS;
    ctx.fillText(`1e${e}`, x0 - 4, y + 3);
  }
  ctx.textAlign = 'center';
  for (const x of niceTicks(xmin, xmax, 5)) {
    ctx.fillText(formatTick(x), sx(x), y0 + 13);
  }
  ctx.fillText(xLabel, (x0 + x1) / 2, y0 + 26);
  ctx.strokeStyle = AXIS;
  ctx.beginPath();
  ctx.moveTo(x0, y1);
  ctx.lineTo(x0, y0);
  ctx.lineTo(x1, y0);
  ctx.stroke();

  series.forEach((s, k) => {
    ctx.strokeStyle = s.color;
    ctx.fillStyle = s.color;
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    let started = false;
    for (let i = 0; i < s.y.length; i++) {
      if (!(s.y[i] > 0)) continue;
      const [px, py] = [sx(s.x[i]), sy(s.y[i])];
      if (started) ctx.lineTo(px, py);
      else ctx.moveTo(px, py);
      started = true;
    }
    ctx.stroke();
    if (s.y.length <= 40) {
      for (let i = 0; i < s.y.length; i++) {
        if (s.y[i] > 0) ctx.fillRect(sx(s.x[i]) - 2, sy(s.y[i]) - 2, 4, 4);
      }
    }
    ctx.lineWidth = 1;
    ctx.textAlign = 'right';
    ctx.fillText(s.label, x1, y1 + 12 + 13 * k);
  });
}

function niceTicks(min, max, count) {
  const span = max - min || 1;
  const raw = span / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= count) ?? 10 * mag;
  const ticks = [];
  for (let x = Math.ceil(min / step) * step; x <= max + 1e-9; x += step) ticks.push(x);
  return ticks;
}

function formatTick(x) {
  return Math.abs(x) >= 1000 ? `${(x / 1000).toFixed(x % 1000 ? 1 : 0)}k` : String(+x.toFixed(2));
}
