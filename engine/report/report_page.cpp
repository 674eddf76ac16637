#include "report_page.hpp"

#include <fmt/format.h>

#include <cmath>

#include "report_assets.hpp"

namespace mountscreen::report {

namespace {

std::string esc(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Inside <script>: a "</script" or "<!--" in the data must not end the element.
std::string script_safe(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

std::string shown(double v, bool percent = false) {
  if (!std::isfinite(v)) return "&ndash;";
  if (percent) return fmt::format("{:.1f}&nbsp;%", 100.0 * v);
  if (std::abs(v) >= 100) return fmt::format("{:.1f}", v);  // thresholds: 340.0, 385.8
  return fmt::format("{:.4g}", v);
}

// One table cell carrying its exact value for machines.
std::string cell(const std::string& key, std::size_t set, double v, bool percent = false) {
  return fmt::format("<td data-key=\"{}\" data-set=\"{}\" data-value=\"{}\">{}</td>", key, set,
                     std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string("null"), shown(v, percent));
}
std::string cell(const std::string& key, std::size_t set, std::int64_t v) {
  return fmt::format("<td data-key=\"{}\" data-set=\"{}\" data-value=\"{}\">{}</td>", key, set, v, v);
}

constexpr const char* kStyle = R"CSS(
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1d2330;background:#f6f7f9}
main{max-width:1280px;margin:0 auto;padding:18px 28px 40px}
h1{font-size:22px;margin:8px 0 2px}h2{font-size:17px;margin:26px 0 8px;border-bottom:1px solid #d9dde3;padding-bottom:4px}
h3{font-size:15px;margin:14px 0 6px}
.meta{color:#555;margin:0 0 10px}
table{border-collapse:collapse;background:#fff;margin:4px 0 10px}
th,td{border:1px solid #d9dde3;padding:3px 10px;text-align:right}th{background:#eef1f5}
td:first-child,th:first-child{text-align:left}
pre{background:#fff;border:1px solid #d9dde3;padding:8px 10px;overflow:auto;font-size:12.5px;max-height:320px;margin:4px 0}
details{margin:4px 0}summary{cursor:pointer;color:#244a7a}
.charts{display:flex;flex-wrap:wrap;gap:14px}
.chart{background:#fff;border:1px solid #d9dde3;padding:8px}
.note{color:#666;font-size:12.5px;margin:2px 0 6px}
.kv{width:100%;table-layout:fixed}.kv td{text-align:left;word-break:break-all;vertical-align:top}.kv td:first-child{width:200px}
)CSS";

constexpr std::string_view kPageScript = R"JS(
// The page script: instantiates the charts (Vega-Lite, compiled to Vega at build time:
// chart_specs.mjs) with the model's values. Bins, samples and boundaries come from
// C++; this only lays them out.
(function () {
  const M = JSON.parse(document.getElementById('report-model').textContent);
  const T = JSON.parse(document.getElementById('chart-templates').textContent);
  // Readiness, for people and tests: performance marks 'mountscreen:first-chart',
  // 'mountscreen:histograms' and 'mountscreen:all-charts' (ms since navigation start,
  // also in window.mountscreenReportTimes), body[data-ready] = '1' when every chart is
  // drawn, and each chart's Vega view in window.mountscreenViews by element id.
  const times = {};
  const views = {};
  window.mountscreenReportTimes = times;
  window.mountscreenViews = views;
  const mark = (name) => { times[name.replace(/-/g, '_') + '_ms'] = performance.mark('mountscreen:' + name).startTime; };
  // A template with its placeholders filled (chart_specs.mjs says how) and its named
  // datasets given their rows. A missing value is an error, not an empty chart.
  const exprKeys = new Set(['signal', 'expr', 'test', 'update']);
  const value = (vals, name) => {
    if (!(name in vals)) throw new Error('chart template: no value for @' + name + '@');
    return vals[name];
  };
  const fill = (node, vals, key) => {
    if (typeof node === 'string') {
      const whole = /^@([a-z_]+)@$/.exec(node);
      if (whole) return value(vals, whole[1]);
      return node.replace(/@([a-z_]+)@/g, (_, n) => {
        const v = String(value(vals, n));
        return exprKeys.has(key) ? JSON.stringify(v).slice(1, -1) : v;  // inside a "..." literal
      });
    }
    if (Array.isArray(node)) return node.map((x) => fill(x, vals, key));
    if (node !== null && typeof node === 'object') {
      const out = {};
      for (const k of Object.keys(node)) out[k] = fill(node[k], vals, k);
      return out;
    }
    return node;
  };
  const chart = (template, vals, datasets) => {
    const spec = fill(template, vals, null);
    for (const [name, rows] of Object.entries(datasets)) {
      const d = spec.data.find((x) => x.name === name);
      if (!d) throw new Error('chart template: no dataset ' + name);
      d.values = rows;
    }
    return spec;
  };
  const embed = (el, spec, renderer, tooltip = true) =>
    vegaEmbed(el, spec, {mode: 'vega', renderer, tooltip, actions: {export: true, source: true, compiled: false, editor: false}}).then((r) => {
      views[el.id] = r.view;
      if (times.first_chart_ms === undefined) mark('first-chart');
    });
  // A scatterplot point's tooltip: the point under the pointer in the chart's cloud
  // (the picture of its points, below), shown as the plotted columns, the metric (5
  // significant digits) and whether it is included, by the tooltip handler vega-embed
  // gave the first histogram (vega-embed does not export it; the handlers of all
  // charts share one tooltip element anyway). Elsewhere on the picture: no tooltip.
  const pointTooltip = (p, id) => (handler, event, item, value) => {
    const show = views['hist-0'].tooltip();
    if (item && item.mark.name === 'cloud_marks') {
      const c = clouds[id], i = c.under(event, item);
      const f = views['hist-0'].locale().format('.5~g');
      value = i < 0 ? null : {[p.x]: f(c.x(i)), [p.y]: f(c.y(i)), [M.metric]: f(c.v(i)), setup: c.inc[i] ? 'included' : 'excluded'};
    }
    return show(handler, event, item, value);
  };

  // A scatterplot's points are one picture (chart_specs.mjs says why): the canvas that
  // mountscreenCloud paints, for the scales' current domains and the legend
  // selection, from the sample's columns. It paints what Vega would for a symbol mark
  // of the same encoding: in sample order, each point its colour from the chart's own
  // colour scale (256 steps over its domain), its opacity, a circle or a cross of the
  // template's sizes, anti-aliased as the browser draws that shape (its coverage
  // masks, for 4 x 4 sub-pixel positions of the centre), blended over the points
  // before it (the WebAssembly painter, cloud.wat), on a canvas of the plot's size in
  // device pixels. Vega draws the canvas under its axes, boundary lines and legends,
  // and writes it into PNG and SVG exports.
  const clouds = {};  // by chart element id; window.mountscreenClouds, for tests
  window.mountscreenClouds = clouds;
  // Vega's symbol shapes of area `size` (px^2) centred at 0: a path, and whether a
  // point lies inside (for the tooltip).
  const shapes = {
    circle: {path: (ctx, x, y, r) => { ctx.moveTo(x + r, y); ctx.arc(x, y, r, 0, 2 * Math.PI); },
             inside: (r) => (x, y) => x * x + y * y <= r * r},
    cross: {path: (ctx, x, y, r) => {
              const s = r / 2.5;
              ctx.moveTo(x - r, y - s);
              for (const [u, v] of [[-r, s], [-s, s], [-s, r], [s, r], [s, s], [r, s], [r, -s], [s, -s], [s, -r], [-s, -r], [-s, -s]]) ctx.lineTo(x + u, y + v);
              ctx.closePath();
            },
            inside: (r) => (x, y) => { const s = r / 2.5, ax = Math.abs(x), ay = Math.abs(y); return (ax <= r && ay <= s) || (ax <= s && ay <= r); }},
  };
  const kSub = 4;
  // The coverage masks of a shape of area `size` at `dpr` device pixels a px, one per
  // sub-pixel position of its centre (kSub x kSub), each as the pixels it covers:
  // offsets from the centre's pixel and coverage, read back from the shape drawn by
  // the browser (anti-aliased as Vega's own symbols would be). Made once a page for
  // each shape, size and dpr.
  const maskCache = {};
  const masks = (shape, size, dpr) => {
    const name = [shape, size, dpr].join();
    if (maskCache[name]) return maskCache[name];
    const r = Math.sqrt(size) / 2, rd = r * dpr, h = Math.ceil(rd) + 1, m = 2 * h + 1;
    const cv = document.createElement('canvas');
    cv.width = kSub * kSub * m, cv.height = m;
    const ctx = cv.getContext('2d', {willReadFrequently: true});
    ctx.beginPath();
    for (let q = 0; q < kSub * kSub; q++) shapes[shape].path(ctx, q * m + h + ((q % kSub) + 0.5) / kSub, h + (Math.floor(q / kSub) + 0.5) / kSub, rd);
    ctx.fill();
    const px = ctx.getImageData(0, 0, cv.width, m).data, dx = [], dy = [], cov = [], start = [], count = [];
    for (let q = 0; q < kSub * kSub; q++) {
      start.push(dx.length);
      for (let j = 0; j < m; j++) {
        for (let i = 0; i < m; i++) {
          const a = px[(j * cv.width + q * m + i) * 4 + 3];
          if (a > 0) dx.push(i - h), dy.push(j - h), cov.push(a / 255);
        }
      }
      count.push(dx.length - start[q]);
    }
    return (maskCache[name] = {dx: Int32Array.from(dx), dy: Int32Array.from(dy), cov: Float32Array.from(cov), start, count, r,
                               inside: shapes[shape].inside(r)});
  };
  const rgb = (css) => {
    let m = /^rgba?\(\s*([\d.]+)[,\s]+([\d.]+)[,\s]+([\d.]+)/.exec(css);
    if (m) return [+m[1], +m[2], +m[3]];
    m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(css);
    if (m) return [parseInt(m[1], 16), parseInt(m[2], 16), parseInt(m[3], 16)];
    throw new Error('scatterplot: colour ' + css + ' not understood');
  };
  // The painter (cloud.wat), compiled when the first cloud is painted; one instance
  // for every chart. Where the browser runs no WebAssembly (Safari's Lockdown Mode, a
  // policy), the same three functions in JavaScript over the same memory layout (slower
  // when cold, the same picture; the report_nowasm test checks it).
  let kernel = null;
  const painter = () => {
    if (!kernel) {
      if (typeof WebAssembly === 'object') {
        const module = new WebAssembly.Module(bytes(document.getElementById('cloud-kernel').textContent));
        kernel = new WebAssembly.Instance(module, {}).exports;
      } else {
        kernel = scriptPainter();
      }
    }
    return kernel;
  };
  const scriptPainter = () => {
    const memory = {buffer: new ArrayBuffer(65536), grow(pages) {
      const b = new ArrayBuffer(this.buffer.byteLength + 65536 * pages);
      new Uint8Array(b).set(new Uint8Array(this.buffer));
      this.buffer = b;
    }};
    const byte = (v) => Math.min(255, Math.trunc(Math.max(0, v + 0.5)));
    return {
      memory,
      place(n, cx, cy, cv, ax, bx, ay, by, W, H, margin, xs, ys) {
        const b = memory.buffer, qx = new Uint16Array(b, cx, n), qy = new Uint16Array(b, cy, n), qv = new Uint16Array(b, cv, n);
        const X = new Float32Array(b, xs, n), Y = new Float32Array(b, ys, n);
        for (let i = 0; i < n; i++) {
          const x = ax + bx * qx[i], y = ay + by * qy[i];
          const out = qx[i] === 65535 || qy[i] === 65535 || qv[i] === 65535 || x < -margin || x > W + margin || y < -margin || y > H + margin;
          X[i] = out ? NaN : x, Y[i] = out ? NaN : y;
        }
      },
      steps(n, cv, a, b, out) {
        const q = new Uint16Array(memory.buffer, cv, n), o = new Uint8Array(memory.buffer, out, n);
        for (let i = 0; i < n; i++) o[i] = q[i] === 65535 ? 0 : byte(Math.max(0, Math.fround(a + b * q[i])));
      },
      paint(n, W, H, xs, ys, steps, inc, lut, tab, dx, dy, cov, alpha, out) {
        const b = memory.buffer, X = new Float32Array(b, xs, n), Y = new Float32Array(b, ys, n), st = new Uint8Array(b, steps, n);
        const sh = new Uint8Array(b, inc, n), L = new Float32Array(b, lut, 768), T = new Int32Array(b, tab, 64), A = new Float32Array(b, alpha, 2);
        const DX = new Int32Array(b, dx), DY = new Int32Array(b, dy), C = new Float32Array(b, cov), o = new Uint8Array(b, out, 4 * W * H);
        o.fill(0);
        for (let i = 0; i < n; i++) {
          if (X[i] !== X[i] || Y[i] !== Y[i]) continue;
          const ix = Math.floor(X[i]), iy = Math.floor(Y[i]), s = sh[i];
          const q = 4 * Math.min(3, Math.trunc((Y[i] - iy) * 4)) + Math.min(3, Math.trunc((X[i] - ix) * 4));
          const first = T[2 * (16 * s + q)], end = first + T[2 * (16 * s + q) + 1];
          const r = L[st[i]], g = L[256 + st[i]], bl = L[512 + st[i]], a0 = A[s];
          for (let t = first; t < end; t++) {
            const x = ix + DX[t], y = iy + DY[t];
            if (x < 0 || x >= W || y < 0 || y >= H) continue;
            const a = Math.fround(a0 * C[t]), k = 1 - a, p = 4 * (y * W + x);
            o[p] = byte(r * a + o[p] * k), o[p + 1] = byte(g * a + o[p + 1] * k), o[p + 2] = byte(bl * a + o[p + 2] * k);
            o[p + 3] = byte(255 * a + o[p + 3] * k);
          }
        }
        for (let p = 0; p < o.length; p += 4) {
          if (o[p + 3] > 0) {
            const k = 255 / o[p + 3];
            o[p] = byte(o[p] * k), o[p + 1] = byte(o[p + 1] * k), o[p + 2] = byte(o[p + 2] * k);
          }
        }
      },
    };
  };
  const kGrid = 8;  // px: the cells of the index that finds the point under the pointer
  // A cloud of the sample's columns x, y, v (column(), below) and inc (0 excluded, 1
  // included); `look` is the template's usermeta.cloud.
  const cloud = (id, cols, inc, look) => {
    const n = inc.length, px = new Float32Array(n), py = new Float32Array(n);
    // x(i), y(i), v(i): a point's values; draws: how often it was painted; paint_ms:
    // how long the last paint took.
    const c = {x: (i) => cols.x.at(i), y: (i) => cols.y.at(i), v: (i) => cols.v.at(i), inc, n, draws: 0, paint_ms: null, canvas: null};
    const canvases = [document.createElement('canvas'), document.createElement('canvas')];
    let key = null, lut = null, shapeOf = null, index = null, plot = null;
    c.paint = (view, xd, yd, xr, yr, vd, store) => {
      const dpr = window.devicePixelRatio || 1;
      const picked = new Set(store.map((t) => t.values[0]));
      const want = JSON.stringify([xd, yd, xr, yr, vd, [...picked], dpr]);
      if (want === key) return c.canvas;
      key = want;
      const t0 = performance.now();
      if (n > 0 && (!lut || lut.dpr !== dpr || lut.vd.join() !== vd.join())) {
        const colour = view.scale('color');
        lut = {dpr, vd: vd.slice(), rgb: new Float32Array(768)};  // 256 reds, greens, blues
        for (let k = 0; k < 256; k++) [lut.rgb[k], lut.rgb[256 + k], lut.rgb[512 + k]] = rgb(colour(vd[0] + (vd[1] - vd[0]) * k / 255));
        shapeOf = [masks(look.excluded.shape, look.excluded.size, dpr), masks(look.included.shape, look.included.size, dpr)];
      }
      const w = Math.abs(xr[1] - xr[0]), h = Math.abs(yr[0] - yr[1]), W = Math.max(1, Math.round(w * dpr)), H = Math.max(1, Math.round(h * dpr));
      // The painter's memory (cloud.wat says what each array holds), grown to fit.
      const K = shapeOf[0].dx.length + shapeOf[1].dx.length;
      let end = 0;
      const take = (size) => { const at = end; end += Math.ceil(size / 16) * 16; return at; };
      const pLut = take(3072), pTab = take(256), pAlpha = take(8), pDx = take(4 * K), pDy = take(4 * K), pCov = take(4 * K);
      const pXs = take(4 * n), pYs = take(4 * n), pSteps = take(n), pInc = take(n), pOut = take(4 * W * H);
      const pCx = take(2 * n), pCy = take(2 * n), pCv = take(2 * n);
      const k = painter();
      if (end > k.memory.buffer.byteLength) k.memory.grow(Math.ceil((end - k.memory.buffer.byteLength) / 65536));
      const buf = k.memory.buffer;
      new Float32Array(buf, pLut, 768).set(lut.rgb);
      const tab = new Int32Array(buf, pTab, 64);
      let first = 0;
      shapeOf.forEach((S, si) => {
        new Int32Array(buf, pDx + 4 * first, S.dx.length).set(S.dx);
        new Int32Array(buf, pDy + 4 * first, S.dy.length).set(S.dy);
        new Float32Array(buf, pCov + 4 * first, S.cov.length).set(S.cov);
        for (let q = 0; q < kSub * kSub; q++) tab[2 * (16 * si + q)] = first + S.start[q], tab[2 * (16 * si + q) + 1] = S.count[q];
        first += S.dx.length;
      });
      new Float32Array(buf, pAlpha, 2).set(['excluded', 'included'].map((s) => (picked.size === 0 || picked.has(s) ? look.opacity : look.faded)));
      new Uint8Array(buf, pInc, n).set(inc);
      new Uint16Array(buf, pCx, n).set(cols.x.codes), new Uint16Array(buf, pCy, n).set(cols.y.codes), new Uint16Array(buf, pCv, n).set(cols.v.codes);
      // The colour steps, over the colour scale's domain.
      const span = (vd[1] - vd[0]) || 1;
      k.steps(n, pCv, 255 * (cols.v.lo - vd[0]) / span, 255 * cols.v.k / span, pSteps);
      // Centres in pixels from the plot's top left corner (range('y') runs from the
      // bottom up), NaN for a point with a missing value or more than 8 px outside the
      // plot: kept for the tooltip, then in device pixels for the painter.
      const x0 = Math.min(xr[0], xr[1]), y0 = Math.min(yr[0], yr[1]);
      const sx = (xr[1] - xr[0]) / ((xd[1] - xd[0]) || 1), sy = (yr[1] - yr[0]) / ((yd[1] - yd[0]) || 1);
      const place = (d) => k.place(n, pCx, pCy, pCv, d * (xr[0] - x0 + (cols.x.lo - xd[0]) * sx), d * cols.x.k * sx,
                                   d * (yr[0] - y0 + (cols.y.lo - yd[0]) * sy), d * cols.y.k * sy, d * w, d * h, d * 8, pXs, pYs);
      place(1);
      px.set(new Float32Array(buf, pXs, n)), py.set(new Float32Array(buf, pYs, n));
      if (dpr !== 1) place(dpr);
      k.paint(n, W, H, pXs, pYs, pSteps, pInc, pLut, pTab, pDx, pDy, pCov, pAlpha, pOut);
      const canvas = canvases[c.draws++ % 2];  // a new object each time, so Vega redraws
      canvas.width = W, canvas.height = H;
      canvas.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(buf, pOut, 4 * W * H), W, H), 0, 0);
      index = null, plot = {w, h};
      c.paint_ms = performance.now() - t0;
      return (c.canvas = canvas);
    };
    // The point under the pointer (a DOM event over the cloud's image item): of the
    // points whose shape, 1 px larger, holds it, the one drawn last, as Vega would pick
    // the topmost symbol; -1 for none.
    c.under = (event, item) => {
      let gx = item.x || 0, gy = item.y || 0;
      for (let g = item.mark.group; g; g = g.mark && g.mark.group) gx += g.x || 0, gy += g.y || 0;
      // Vega draws the scene at its origin plus its padding (vega-view's offset()).
      const box = document.querySelector('#' + id + ' canvas').getBoundingClientRect();
      const [ox, oy] = views[id].origin(), pad = views[id].padding();
      return c.at(event.clientX - box.left - pad.left - ox - gx, event.clientY - box.top - pad.top - oy - gy);
    };
    c.at = (mx, my) => {
      if (!plot) return -1;
      const nx = Math.max(1, Math.ceil(plot.w / kGrid)), ny = Math.max(1, Math.ceil(plot.h / kGrid));
      if (!index) {  // the drawn points by cell of kGrid px, in drawing order
        const cellOf = new Int32Array(n), start = new Int32Array(nx * ny + 1);
        for (let i = 0; i < n; i++) {
          const cx = Math.floor(px[i] / kGrid), cy = Math.floor(py[i] / kGrid);
          cellOf[i] = px[i] === px[i] && cx >= 0 && cx < nx && cy >= 0 && cy < ny ? cx + nx * cy : -1;
          if (cellOf[i] >= 0) start[cellOf[i] + 1]++;
        }
        for (let k = 0; k < nx * ny; k++) start[k + 1] += start[k];
        const order = new Int32Array(start[nx * ny]), next = start.slice(0, -1);
        for (let i = 0; i < n; i++) if (cellOf[i] >= 0) order[next[cellOf[i]]++] = i;
        index = {start, order};
      }
      let best = -1;
      const reach = 1 + Math.max(shapeOf[0].r, shapeOf[1].r);
      for (let cy = Math.max(0, Math.floor((my - reach) / kGrid)); cy <= Math.min(ny - 1, Math.floor((my + reach) / kGrid)); cy++) {
        for (let cx = Math.max(0, Math.floor((mx - reach) / kGrid)); cx <= Math.min(nx - 1, Math.floor((mx + reach) / kGrid)); cx++) {
          for (let j = index.start[cy * nx + cx], e = index.start[cy * nx + cx + 1]; j < e; j++) {
            const i = index.order[j], S = shapeOf[inc[i]], dx = mx - px[i], dy = my - py[i];
            if (i > best && S.inside(dx * S.r / (S.r + 1), dy * S.r / (S.r + 1))) best = i;
          }
        }
      }
      return best;
    };
    clouds[id] = c;
    return c;
  };
  vega.expressionFunction('mountscreenCloud', function (id, xd, yd, xr, yr, vd, store) {
    return clouds[id].paint(this.context.dataflow, xd, yd, xr, yr, vd, store);
  });

  const jobs = [];
  const B = M.bins;
  const maxAll = Math.max(1, ...B.all);
  const fmt = (v) => (v === null ? 'undefined' : (Math.abs(v) >= 100 ? v.toFixed(1) : Number(v.toPrecision(4)).toString()));

  // The discovery ranking (screen suggest --report), when the model has one.
  if (M.ranking) {
    const R = M.ranking;
    const spec = chart(T.ranking, {title: R.title, subtitle: R.subtitle, axis: R.axis},
                       {bars: R.bars.map((b, i) => Object.assign({order: i}, b))});
    const el = document.getElementById('ranking');
    el.dataset.expectedBars = String(R.bars.length);
    jobs.push(embed(el, spec, 'svg'));
  }

  const hists = document.getElementById('histograms');
  M.rule_sets.forEach((s, si) => {
    const bars = [];
    for (let i = 0; i < B.count; i++) {
      const x0 = B.start + i * B.step, x1 = x0 + B.step, mid = x0 + B.step / 2;
      const add = (series, a, b, c) => { if (c > 0) bars.push({series, x0: a, x1: b, from: x0, to: x1, count: c}); };
      add('all setups', x0, x1, B.all[i]);
      add('included', x0, mid, s.hist.included[i]);
      add('excluded', mid, x1, s.hist.excluded[i]);
    }
    const lines = [];
    if (M.limit.value !== null) lines.push({value: M.limit.value, label: 'limit ' + fmt(M.limit.value), colour: '#000000', ypix: 10});
    if (s.switch_over !== null) lines.push({value: s.switch_over, label: 'switch-over ' + fmt(s.switch_over), colour: '#d4a000', ypix: 26});
    const spec = chart(T.histogram, {
      width: M.rule_sets.length > 1 ? 490 : 900,
      title: s.name,
      subtitle: `${M.metric} histogram: included ${s.included}, excluded ${s.excluded}; bins of ${B.step} over all ${M.rows} rows`,
      metric: M.metric,
      x_domain: [B.start, B.start + B.count * B.step],
      y_domain: [0, maxAll],
    }, {bars, lines});
    const el = document.createElement('div');
    el.className = 'chart histogram';
    el.id = 'hist-' + si;
    el.dataset.expectedBars = String(bars.length);
    hists.appendChild(el);
    jobs.push(embed(el, spec, 'svg'));
  });

  // A scatterplot's sample arrives as base64 columns of 16-bit codes over [lo, hi]
  // (report.cpp, quantised()); 65535 is a missing value (NaN here). Uint8Array.fromBase64 decodes
  // natively where the browser has it (2025 on); atob otherwise.
  const bytes = (b64) => {
    if (Uint8Array.fromBase64) return Uint8Array.fromBase64(b64);
    const bin = atob(b64), out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  };
  // A column: its codes (little-endian, as every browser's platform is; swapped
  // otherwise), lo and the step k, and at(i), the value of row i.
  const littleEndian = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
  const column = (c) => {
    const b = bytes(c.codes), codes = new Uint16Array(b.buffer, b.byteOffset, b.length >> 1);
    if (!littleEndian) for (let i = 0; i < codes.length; i++) codes[i] = b[2 * i] | (b[2 * i + 1] << 8);
    const k = (c.hi - c.lo) / 65534;
    return {codes, lo: c.lo, k, at: (i) => (codes[i] === 65535 ? NaN : c.lo + codes[i] * k)};
  };
  // Where a boundary's label goes: of a few points along its line and a few places
  // around each (above, below, beside), the one whose label box stays inside the plot,
  // clear of its own line, farthest from the other boundaries (clear by 30 px is clear
  // enough) and over the fewest points. Positions are in data units, so the label
  // moves with its line when the chart is zoomed.
  const kW = 520, kH = 400;
  // The sample's points in pixels, sorted into cells of 16 px, so that counting the
  // points under a label box visits the cells it overlaps instead of every point (the
  // count is the same; over all 20 000 points it was a tenth of the open time).
  const kCell = 16, kNx = Math.ceil(kW / kCell), kNy = Math.ceil(kH / kCell);
  const cellOf = (v, n) => Math.min(n - 1, Math.max(0, Math.floor(v / kCell)));
  const pointGrid = (cols, dom) => {
    // The pixels by the painter's place (cloud.wat), as the cloud's first paint has them.
    const sx = kW / ((dom.x[1] - dom.x[0]) || 1), sy = kH / ((dom.y[1] - dom.y[0]) || 1), n = cols.x.codes.length;
    const k = painter(), pCx = 0, pCy = pCx + 2 * n, pCv = pCy + 2 * n, pXs = Math.ceil((pCv + 2 * n) / 16) * 16, pYs = pXs + 4 * n;
    if (pYs + 4 * n > k.memory.buffer.byteLength) k.memory.grow(Math.ceil((pYs + 4 * n - k.memory.buffer.byteLength) / 65536));
    const buf = k.memory.buffer;
    new Uint16Array(buf, pCx, n).set(cols.x.codes), new Uint16Array(buf, pCy, n).set(cols.y.codes), new Uint16Array(buf, pCv, n).set(cols.v.codes);
    k.place(n, pCx, pCy, pCv, (cols.x.lo - dom.x[0]) * sx, cols.x.k * sx, (dom.y[1] - cols.y.lo) * sy, -cols.y.k * sy, kW, kH, 16, pXs, pYs);
    const px = new Float32Array(buf, pXs, n).slice(), py = new Float32Array(buf, pYs, n).slice(), cell = new Int32Array(n);
    const start = new Int32Array(kNx * kNy + 1);
    for (let i = 0; i < n; i++) {
      // A point without coordinates (or far outside) never lies under a box; it goes nowhere.
      cell[i] = Number.isNaN(px[i]) ? -1 : cellOf(px[i], kNx) + kNx * cellOf(py[i], kNy);
      if (cell[i] >= 0) start[cell[i] + 1]++;
    }
    for (let c = 0; c < kNx * kNy; c++) start[c + 1] += start[c];
    const gx = new Float32Array(start[kNx * kNy]), gy = new Float32Array(gx.length), next = start.slice(0, -1);
    for (let i = 0; i < n; i++) if (cell[i] >= 0) gx[next[cell[i]]] = px[i], gy[next[cell[i]]++] = py[i];
    return (c, halfW, halfH) => {  // points strictly inside the box of half sizes halfW, halfH at c
      let covered = 0;
      const cy1 = cellOf(c.y + halfH, kNy), cx0 = cellOf(c.x - halfW, kNx), cx1 = cellOf(c.x + halfW, kNx);
      for (let cy = cellOf(c.y - halfH, kNy); cy <= cy1; cy++) {
        for (let j = start[cy * kNx + cx0], e = start[cy * kNx + cx1 + 1]; j < e; j++) {
          if (Math.abs(gx[j] - c.x) < halfW && Math.abs(gy[j] - c.y) < halfH) covered++;
        }
      }
      return covered;
    };
  };
  const labelSpot = (b, others, dom, under) => {
    const sx = kW / ((dom.x[1] - dom.x[0]) || 1), sy = kH / ((dom.y[1] - dom.y[0]) || 1);
    const px = (pt) => ({x: (pt.x - dom.x[0]) * sx, y: (dom.y[1] - pt.y) * sy});  // pixels, y down
    const dense = (lines) => {  // every 4 px along the lines
      const out = [];
      for (const o of lines) {
        for (let i = 0; i + 1 < o.points.length; i++) {
          const a = o.points[i], c = o.points[i + 1];
          if (a.seg !== c.seg) continue;
          const pa = px(a), pc = px(c), n = Math.max(1, Math.ceil(Math.hypot(pc.x - pa.x, pc.y - pa.y) / 4));
          for (let k = 0; k <= n; k++) out.push({x: pa.x + (pc.x - pa.x) * k / n, y: pa.y + (pc.y - pa.y) * k / n});
        }
      }
      return out;
    };
    const own = dense([b]), near = dense(others);
    const halfW = 3.6 * b.text.length + 4, halfH = 8;
    const gap = (pts, c, cap) => {
      let g = cap;
      for (const q of pts) g = Math.min(g, Math.max(Math.abs(q.x - c.x) - halfW, Math.abs(q.y - c.y) - halfH));
      return g;
    };
    const around = [[0, -halfH - 3], [halfW + 4, -halfH - 3], [-halfW - 4, -halfH - 3],
                    [0, halfH + 3], [halfW + 4, halfH + 3], [-halfW - 4, halfH + 3]];
    let best = null, bestScore = -Infinity;
    for (const f of [0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9]) {
      const a = px(b.points[Math.round(f * (b.points.length - 1))]);
      for (const [dx, dy] of around) {
        const c = {x: a.x + dx, y: a.y + dy};
        const inside = c.x - halfW >= 0 && c.x + halfW <= kW && c.y - halfH >= 0 && c.y + halfH <= kH;
        const score = (inside ? 0 : -1000) + 10 * Math.min(gap(own, c, 2), 2) + gap(near, c, 30) - under(c, halfW, halfH) / 4;
        if (score > bestScore) bestScore = score, best = c;
      }
    }
    return {x: dom.x[0] + best.x / sx, y: dom.y[1] - best.y / sy, text: b.text};
  };
  const scat = document.getElementById('scatterplots');
  const later = [];  // scatterplots: drawn after the first paint, one task each
  let k = 0;
  M.rule_sets.forEach((s, si) => {
    const S = s.sample;
    // The subtitle in lines no wider than the plot.
    const note = S.shown === S.valid
      ? [`all ${S.valid} valid setups shown`]
      : [`${S.shown} of ${S.valid} valid setups shown, stratified: ${S.band_taken} of the ${S.band_size}`,
         `nearest the boundary (closest tenth by margin), ${S.rest_taken} of the other ${S.rest_size};`,
         'the boundary region is drawn denser than the data'];
    s.scatter.forEach((p) => {
      const el = document.createElement('div');
      el.className = 'chart scatter';
      el.dataset.set = String(si);
      el.id = 'scatter-' + k;
      el.dataset.boundaries = String(p.boundaries.length);
      scat.appendChild(el);
      // Built when its turn comes, after the histograms are drawn.
      later.push(() => {
        const cols = {x: column(p.xs), y: column(p.ys), v: column(p.v)};
        cloud(el.id, cols, bytes(p.inc), T.scatter.usermeta.cloud);
        const bpts = [];
        p.boundaries.forEach((b) => {
          b.points.forEach((pt) => bpts.push({x: pt.x, y: pt.y, key: b.label + ':' + pt.seg, requirement: b.text}));
        });
        // The axes' domains, rounded as Vega would ('nice'), fixed here so that the label
        // placement sees the chart's own pixel mapping. No domain: no point has both
        // coordinates (report.cpp), and the plot is an empty unit square.
        const nice = (d) => vega.scale('linear')().domain(d[0] === null ? [0, 1] : d).nice().domain();
        const dom = {x: nice(p.domain.x), y: nice(p.domain.y)};
        const under = p.boundaries.length ? pointGrid(cols, dom) : null;
        const labels = p.boundaries.map((b, bi) => labelSpot(b, p.boundaries.filter((o, oi) => oi !== bi), dom, under));
        const spec = chart(T.scatter, {
          title: `${s.name}: ${p.y} against ${p.x}`,
          subtitle: [...note, 'circles included, crosses excluded (click the legend to show one);',
                     (p.boundaries.length ? 'red: requirement boundary' : 'no requirement reads only these two columns: no boundary drawn') +
                     '; drag to pan, wheel to zoom'],
          x: p.x, y: p.y, metric: M.metric,
          x_domain: dom.x, y_domain: dom.y, v_domain: p.v_domain,
        }, {cloud: [{cloud: el.id}], points: [], boundaries: bpts, labels});
        return embed(el, spec, 'canvas', pointTooltip(p, el.id));
      });
      k++;
    });
  });
  if (k === 0) scat.textContent = 'No plane to plot: the rule sets reference no column but the metric (use --scatter X,Y).';

  // The header, tables and histograms show first; the heavier scatterplots follow
  // in their own tasks so the page is readable while they draw.
  const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));
  Promise.all(jobs)
    .then(() => { mark('histograms'); return new Promise((r) => requestAnimationFrame(() => r())); })
    .then(async () => {
      for (const draw of later) { await nextTask(); await draw(); }
      mark('all-charts');
      document.body.dataset.ready = '1';
    })
    .catch((e) => { console.error('report: ' + e); document.body.dataset.ready = 'error'; });
})();
)JS";

}  // namespace

std::string html_escape(std::string_view s) { return esc(s); }

std::string render_page(const PageInput& in) {
  const auto& run = *in.run;
  const auto& sets = *in.sets;
  const auto& rep = run.report;
  std::string h;
  h.reserve(1 << 21);
  std::string title = "mountscreen report: ";
  for (std::size_t i = 0; i < rep.rule_sets.size(); ++i) {
    const auto& p = rep.rule_sets[i].path;
    const auto slash = p.find_last_of('/');
    title += (i ? " vs " : "") + (slash == std::string::npos ? p : p.substr(slash + 1));
  }
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">\n";
  h += fmt::format("<title>{}</title>\n<style>{}</style>\n</head><body><main>\n", esc(title), kStyle);
  h += fmt::format("<h1>{}</h1>\n", esc(title));
  h += fmt::format("<p class=\"meta\">Generated {} by mountscreen {} &middot; dataset <code>{}</code>, "
                   "<span data-key=\"n_total\" data-value=\"{}\">{}</span> rows &middot; limit threshold {} = "
                   "<span data-key=\"limit.value\" data-value=\"{:.17g}\">{}</span> ({})</p>\n",
                   esc(in.generated_at), esc(in.version), esc(rep.dataset), rep.rows, rep.rows,
                   esc(sets.front()->metric), rep.limit, shown(rep.limit), esc(rep.limit_source));

  // Summary: one column per rule set (for several: the paper's Table 2).
  h += rep.rule_sets.size() > 1 ? "<h2>Summary (Table 2)</h2>\n" : "<h2>Summary</h2>\n";
  h += "<table id=\"summary\"><thead><tr><th></th>";
  for (const auto& s : rep.rule_sets) h += fmt::format("<th>{}</th>", esc(s.path));
  h += "</tr></thead><tbody>\n";
  auto row = [&](const char* label, auto&& f) {
    h += fmt::format("<tr><td>{}</td>", label);
    for (std::size_t i = 0; i < rep.rule_sets.size(); ++i) h += f(i, rep.rule_sets[i]);
    h += "</tr>\n";
  };
  using RS = screen::RuleSetReport;
  row("valid setups", [](std::size_t i, const RS& s) { return cell("n_valid", i, s.counts.valid); });
  row("invalid setups", [](std::size_t i, const RS& s) { return cell("n_invalid", i, s.counts.invalid); });
  row("included", [](std::size_t i, const RS& s) { return cell("n_included", i, s.counts.included); });
  row("excluded", [](std::size_t i, const RS& s) { return cell("n_excluded", i, s.counts.excluded); });
  row("BT at limit", [](std::size_t i, const RS& s) { return cell("limit.BT", i, s.limit.bt); });
  row("AT-I at limit", [](std::size_t i, const RS& s) { return cell("limit.AT_I", i, s.limit.at_i); });
  row("BT-E at limit", [](std::size_t i, const RS& s) { return cell("limit.BT_E", i, s.limit.bt_e); });
  row("RPI at limit", [](std::size_t i, const RS& s) { return cell("limit.RPI", i, s.limit.rpi); });
  row("precision at limit", [](std::size_t i, const RS& s) { return cell("limit.precision", i, s.limit.precision, true); });
  row("recall at limit", [](std::size_t i, const RS& s) { return cell("limit.recall", i, s.limit.recall, true); });
  row("switch-over threshold", [](std::size_t i, const RS& s) {
    return s.switchover.defined ? cell("switch_over.value", i, s.switchover.at.threshold)
                                : fmt::format("<td data-key=\"switch_over.value\" data-set=\"{}\" data-value=\"null\" "
                                              "title=\"{}\">undefined</td>", i, esc(s.switchover.reason));
  });
  row("RPI at switch-over", [](std::size_t i, const RS& s) {
    return s.switchover.defined ? cell("switch_over.RPI", i, s.switchover.at.rpi)
                                : fmt::format("<td data-key=\"switch_over.RPI\" data-set=\"{}\" data-value=\"null\">undefined</td>", i);
  });
  h += "</tbody></table>\n";
  h += "<p class=\"note\">BT: setups at or below the threshold; AT-I: above it but included; BT-E: below it but "
       "excluded; RPI = (AT-I + BT-E) / BT, lower is better (docs/screening.md).</p>\n";

  h += in.discovery_html;
  if (in.ranking) h += "<h2>Ranking</h2>\n<div class=\"chart ranking\" id=\"ranking\"></div>\n";
  h += "<h2>Histograms</h2>\n<div class=\"charts\" id=\"histograms\"></div>\n";
  h += "<h2>Scatterplots</h2>\n<div class=\"charts\" id=\"scatterplots\"></div>\n";

  h += "<h2>Requirements</h2>\n";
  for (std::size_t i = 0; i < rep.rule_sets.size(); ++i) {
    const auto& s = rep.rule_sets[i];
    const auto& rules = *sets[i];
    h += fmt::format("<h3>{}</h3>\n<table class=\"requirements\"><thead><tr><th>requirement</th><th style=\"text-align:left\">condition</th>"
                     "<th>fails</th><th>alone excludes</th></tr></thead><tbody>\n", esc(s.path));
    for (std::size_t q = 0; q < s.requirements.size(); ++q) {
      const auto& r = rules.requirements[q];
      const std::string text = r.span.end > r.span.begin && r.span.end <= rules.text.size()
                                   ? rules.text.substr(r.span.begin, r.span.end - r.span.begin)
                                   : std::string();
      h += fmt::format("<tr><td>{}</td><td style=\"text-align:left\"><code>{}</code></td>{}{}</tr>\n",
                       esc(s.requirements[q].label), esc(text),
                       cell(fmt::format("requirements.{}.n_fails", q), i, s.requirements[q].fails),
                       cell(fmt::format("requirements.{}.n_alone_excludes", q), i, s.requirements[q].alone));
    }
    h += "</tbody></table>\n";
    if (!s.params.empty()) {
      h += "<p class=\"note\">params:";
      for (const auto& p : s.params) {
        h += fmt::format("{} <code>{} = {:g}</code>{}", &p == &s.params.front() ? "" : ",", esc(p.name), p.value,
                         p.overridden ? " (--set)" : "");
      }
      h += "</p>\n";
    }
  }
  h += "<p class=\"note\">fails: valid setups that fail the requirement; alone excludes: setups that fail it and "
       "pass every other requirement of the rule set.</p>\n";

  h += "<h2>Rule files</h2>\n";
  for (const auto* s : sets) {
    h += fmt::format("<details open><summary><code>{}</code></summary><pre>{}</pre></details>\n", esc(s->path),
                     esc(s->text));
  }
  h += "<h2>Dataset</h2>\n";
  h += fmt::format("<p><code>{}</code>, {} rows.</p>\n", esc(rep.dataset), rep.rows);
  std::string setup_text;
  std::string kv;
  for (const auto& [k, v] : in.metadata) {
    if (k.rfind("mountscreen.", 0) != 0) continue;
    if (k == "mountscreen.setup") {
      setup_text = v;
      continue;
    }
    // Long values (the parameter ranges, the units of every column) fold away.
    kv += v.size() > 160 ? fmt::format("<tr><td>{}</td><td><details><summary>{} characters</summary><code>{}</code>"
                                       "</details></td></tr>\n", esc(k), v.size(), esc(v))
                         : fmt::format("<tr><td>{}</td><td><code>{}</code></td></tr>\n", esc(k), esc(v));
  }
  if (kv.empty() && setup_text.empty()) {
    h += "<p class=\"note\">No mountscreen provenance metadata (not written by <code>screen generate</code>).</p>\n";
  } else {
    h += "<table class=\"kv\" id=\"provenance\"><tbody>\n" + kv + "</tbody></table>\n";
    if (!setup_text.empty()) {
      h += fmt::format("<details><summary>nominal setup (mountscreen.setup)</summary><pre>{}</pre></details>\n",
                       esc(setup_text));
    }
  }

  h += "<script type=\"application/json\" id=\"report-model\">" + script_safe(in.model) + "</script>\n";
  // The charts, compiled from Vega-Lite at build time; no '<' in them (compile_charts.mjs).
  h += "<script type=\"application/json\" id=\"chart-templates\">";
  h += chart_templates().front().text();
  h += "</script>\n";
  // The scatterplots' point cloud painter, WebAssembly in base64 (cloud.wat).
  h += "<script type=\"application/octet-stream\" id=\"cloud-kernel\">";
  h += cloud_kernel().front().text();
  h += "</script>\n";
  for (const auto& a : scripts()) {
    h += fmt::format("<script>/* {} */\n", a.name);
    h += a.text();
    h += "\n</script>\n";
  }
  h += "<script>\n";
  h += kPageScript;
  h += "\n</script>\n</main></body></html>\n";
  return h;
}

}  // namespace mountscreen::report
