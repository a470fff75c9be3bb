// 2D plots of the server's values: polar plots, curves against an angle, the slice image.
// Nothing here evaluates a BRDF: every number drawn comes from the server.
'use strict';

// Errors of the page itself, kept for people (the status line) and for the browser test.
window.__exploreErrors = [];
window.addEventListener('error', (e) => window.__exploreErrors.push(String(e.message || e)));
window.addEventListener('unhandledrejection', (e) => window.__exploreErrors.push('unhandled rejection: ' + String(e.reason)));

const Plots = (() => {
  const BG = '#101319', GRID = '#2a3140', AXIS = '#5a6478', TEXT = '#8a94a8';
  const DECADES = 3; // log plots span three decades below the largest value

  function begin(canvas) {
    const ctx = canvas.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = BG;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.font = '10px system-ui, sans-serif';
    ctx.lineJoin = 'round';
    return ctx;
  }

  // Map a value to [0, 1] for drawing: linear over [0, vmax], or log over DECADES decades.
  function scaler(vmax, log) {
    if (!(vmax > 0)) return () => 0;
    if (!log) return (v) => Math.max(0, v) / vmax;
    return (v) => (v > 0 ? Math.max(0, 1 + Math.log10(v / vmax) / DECADES) : 0);
  }

  function seriesMax(series, keys) {
    let m = 0;
    for (const s of series) for (const k of keys) for (const v of (s[k] || [])) if (v != null && v > m) m = v;
    return m;
  }

  function fmt(v) {
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a >= 1e4 || a < 1e-3) return v.toExponential(1);
    return Number(v.toPrecision(3)).toString();
  }

  // Polar plot. series: [{color, values, below}] where values[k] is at angle
  // t = -90 + 180 k / n degrees from the normal (positive t to the right), and `below` (optional)
  // the same in the lower half-plane. marks: [{deg, color, label}] directions drawn as rays.
  function polar(canvas, series, { log = false, marks = [], full = false, title = '' } = {}) {
    const ctx = begin(canvas);
    const W = canvas.width, H = canvas.height;
    const cx = W / 2, cy = full ? H / 2 : H - 22;
    const R = full ? Math.min(W / 2 - 14, H / 2 - 14) : Math.min(W / 2 - 14, H - 36);
    const vmax = seriesMax(series, ['values', 'below']);
    const sc = scaler(vmax, log);
    ctx.strokeStyle = GRID;
    ctx.lineWidth = 1;
    for (const f of [0.25, 0.5, 0.75, 1]) {
      ctx.beginPath();
      if (full) ctx.arc(cx, cy, R * f, 0, 2 * Math.PI); else ctx.arc(cx, cy, R * f, Math.PI, 2 * Math.PI);
      ctx.stroke();
    }
    for (let a = -90; a <= 90; a += 30) {
      const t = a * Math.PI / 180;
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(cx + R * Math.sin(t), cy - R * Math.cos(t)); ctx.stroke();
      if (full) { ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(cx - R * Math.sin(t), cy + R * Math.cos(t)); ctx.stroke(); }
    }
    ctx.strokeStyle = AXIS;
    ctx.beginPath(); ctx.moveTo(cx - R - 6, cy); ctx.lineTo(cx + R + 6, cy); ctx.stroke();
    for (const m of marks) {
      const t = m.deg * Math.PI / 180;
      ctx.strokeStyle = m.color; ctx.setLineDash([4, 3]);
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(cx + (R + 4) * Math.sin(t), cy - (R + 4) * Math.cos(t)); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = m.color;
      ctx.fillText(m.label, cx + (R + 4) * Math.sin(t) + (t > 0 ? 2 : -14), cy - (R + 4) * Math.cos(t) - 2);
    }
    for (const s of series) {
      for (const [key, sign] of [['values', 1], ['below', -1]]) {
        const vals = s[key];
        if (!vals) continue;
        const n = vals.length - 1;
        ctx.strokeStyle = s.color; ctx.lineWidth = s.active ? 2 : 1.3;
        ctx.beginPath();
        let pen = false;
        for (let k = 0; k <= n; k++) {
          const v = vals[k];
          if (v == null) { pen = false; continue; }
          const t = (-90 + 180 * k / n) * Math.PI / 180;
          const r = R * sc(v);
          const x = cx + sign * r * Math.sin(t), y = cy - sign * r * Math.cos(t);
          if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
        }
        ctx.stroke();
      }
    }
    ctx.fillStyle = TEXT;
    ctx.fillText(log ? `log, ${DECADES} decades, max ${fmt(vmax)}` : `max ${fmt(vmax)}`, 6, 12);
    if (title) ctx.fillText(title, W - ctx.measureText(title).width - 6, 12);
  }

  // Curves against an angle. series: [{color, xs, ys}] (ys may hold null: a gap).
  function xy(canvas, series, { xmin, xmax, xticks = [], xlabel = '', log = false, ymin0 = true, ylabel = 'f' } = {}) {
    const ctx = begin(canvas);
    const W = canvas.width, H = canvas.height;
    const L = 42, Rm = 8, T = 10, B = 26;
    const pw = W - L - Rm, ph = H - T - B;
    const vmax = seriesMax(series, ['ys']);
    const sc = scaler(vmax, log);
    const X = (x) => L + (x - xmin) / (xmax - xmin) * pw;
    const Y = (u) => T + ph * (1 - u);
    ctx.strokeStyle = GRID; ctx.fillStyle = TEXT; ctx.lineWidth = 1;
    for (const x of xticks) {
      ctx.beginPath(); ctx.moveTo(X(x), T); ctx.lineTo(X(x), T + ph); ctx.stroke();
      const s = `${x}°`;
      ctx.fillText(s, X(x) - ctx.measureText(s).width / 2, H - 12);
    }
    const yt = log ? [0, 1 / 3, 2 / 3, 1] : [0, 0.25, 0.5, 0.75, 1];
    for (const u of yt) {
      ctx.beginPath(); ctx.moveTo(L, Y(u)); ctx.lineTo(L + pw, Y(u)); ctx.stroke();
      const v = log ? vmax * Math.pow(10, (u - 1) * DECADES) : vmax * u;
      const s = vmax > 0 ? fmt(v) : '';
      ctx.fillText(s, L - 4 - ctx.measureText(s).width, Y(u) + 3);
    }
    ctx.strokeStyle = AXIS;
    ctx.strokeRect(L, T, pw, ph);
    for (const s of series) {
      ctx.strokeStyle = s.color; ctx.lineWidth = s.active ? 2 : 1.3;
      ctx.beginPath();
      let pen = false;
      for (let k = 0; k < s.xs.length; k++) {
        const v = s.ys[k];
        if (v == null) { pen = false; continue; }
        const x = X(s.xs[k]), y = Y(sc(v));
        if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
      }
      ctx.stroke();
    }
    ctx.fillStyle = TEXT;
    ctx.fillText(xlabel, L + pw - ctx.measureText(xlabel).width, H - 2);
    ctx.fillText(ylabel + (log ? ' (log)' : ''), 4, H - 2);
    void ymin0;
  }

  // The theta_h x theta_d image: rgb[(row * size + col) * 3 + c] (null below the horizon),
  // row 0 at theta_d = 90 degrees, column 0 at theta_h = 0; scaled by the largest value.
  function slice(canvas, size, rgb, vmax, log) {
    const ctx = begin(canvas);
    const W = canvas.width, H = canvas.height;
    const L = 26, B = 18, side = Math.min(W - L - 4, H - B - 4);
    const img = ctx.createImageData(size, size);
    // Linear: scaled so that the brightest 2% saturate (a specular peak would leave the rest
    // black); log: three decades below the largest value.
    let m = vmax > 0 ? vmax : 1;
    if (!log) {
      const vals = new Float32Array(rgb.length);
      let n = 0;
      for (const v of rgb) if (v != null && v > 0) vals[n++] = v;
      if (n) {
        const sorted = vals.subarray(0, n).sort();
        m = sorted[Math.min(n - 1, Math.floor(0.98 * n))];
      }
    }
    const srgb = (v) => {
      const x = Math.min(1, Math.max(0, v));
      return 255 * (x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055);
    };
    for (let i = 0; i < size * size; i++) {
      for (let c = 0; c < 3; c++) {
        const v = rgb[3 * i + c];
        let u;
        if (v == null) u = 0.03;
        else if (log) u = v > 0 ? Math.max(0, 1 + Math.log10(v / m) / DECADES) : 0;
        else u = v / m;
        img.data[4 * i + c] = srgb(u);
      }
      img.data[4 * i + 3] = 255;
    }
    const tmp = document.createElement('canvas');
    tmp.width = size; tmp.height = size;
    tmp.getContext('2d').putImageData(img, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(tmp, L, 2, side, side);
    ctx.fillStyle = TEXT;
    ctx.fillText('θh →', L + side - 28, H - 4);
    ctx.fillText('0', L, H - 4);
    ctx.save(); ctx.translate(10, 2 + side); ctx.rotate(-Math.PI / 2); ctx.fillText('θd →', side - 28, 0); ctx.restore();
  }

  // An RGB byte image (row 0 at the top), given as a binary string (what atob returns), scaled
  // to fill the canvas.
  function rgbImage(canvas, size, bin) {
    const ctx = canvas.getContext('2d');
    const img = ctx.createImageData(size, size);
    const d = img.data;
    for (let i = 0, j = 0; i < size * size; i++, j += 3) {
      d[4 * i] = bin.charCodeAt(j); d[4 * i + 1] = bin.charCodeAt(j + 1); d[4 * i + 2] = bin.charCodeAt(j + 2);
      d[4 * i + 3] = 255;
    }
    if (canvas.width === size && canvas.height === size) { ctx.putImageData(img, 0, 0); return; }
    const tmp = document.createElement('canvas');
    tmp.width = size; tmp.height = size;
    tmp.getContext('2d').putImageData(img, 0, 0);
    ctx.drawImage(tmp, 0, 0, canvas.width, canvas.height);
  }

  return { polar, xy, slice, rgbImage, fmt };
})();
