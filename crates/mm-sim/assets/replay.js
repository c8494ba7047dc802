// mm-sim replay page: draws the frames that the simulator computed (positions from the
// model's forward kinematics, exported by mm-sim); no kinematics is evaluated here.
(function () {
  'use strict';
  var SVGNS = 'http://www.w3.org/2000/svg';
  var D = JSON.parse(document.getElementById('mm-data').textContent);
  var U = D.units;
  var N = D.frames;
  var DIMS = D.dims;
  var NP = D.names.length;
  var SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10];

  // ---- decoding: integers in fixed units, null = not finite -------------------------
  function decode(a, unit) {
    var out = new Float64Array(a.length);
    for (var i = 0; i < a.length; i++) out[i] = a[i] === null ? NaN : a[i] * unit;
    return out;
  }
  var T = decode(D.t, U.time);
  var PTS = decode(D.pts, U.pos);
  var BASE = new Float64Array(D.base.length);
  for (var i = 0; i < D.base.length; i++) {
    var v = D.base[i];
    BASE[i] = v === null ? NaN : v * (i % 3 === 2 ? U.ang : U.pos);
  }
  var RC = decode(D.rc, U.pos);
  var REF = decode(D.ref, U.pos);
  var F = decode(D.f, U.force);
  var FD = decode(D.fd, U.force);
  var RHO = decode(D.rho, U.pos);
  var ERR = decode(D.err, U.err);
  // Each frame's bucket extremes of |f| (N) and the EE error (m): the charts' envelopes.
  var F_LO = decode(D.f_min, U.force), F_HI = decode(D.f_max, U.force);
  // The measured force (the sensor model's output: noise, bias, drift, delay).
  var FM = decode(D.fm || [], U.force);
  var FM_LO = decode(D.fm_min || [], U.force), FM_HI = decode(D.fm_max || [], U.force);
  var ERR_LO_MM = decode(D.err_min, U.err * 1e3), ERR_HI_MM = decode(D.err_max, U.err * 1e3);
  var CONTACT = D.contact;
  var DURATION = N > 0 ? T[N - 1] : 0;

  function norm(a, i, w) {
    var s = 0;
    for (var k = 0; k < w; k++) s += a[i * w + k] * a[i * w + k];
    return Math.sqrt(s);
  }
  var FN = new Float64Array(N), FDN = new Float64Array(N), FMN = new Float64Array(N), FMAX = 0;
  for (i = 0; i < N; i++) {
    FN[i] = norm(F, i, DIMS);
    FMN[i] = FM.length >= (i + 1) * DIMS ? norm(FM, i, DIMS) : NaN;
    FDN[i] = norm(FD, i, DIMS);
    if (isFinite(FN[i]) && FN[i] > FMAX) FMAX = FN[i];
  }
  function rhoCol(c) {
    var out = new Float64Array(N);
    for (var i = 0; i < N; i++) out[i] = RHO[i * 6 + c];
    return out;
  }
  var RHO_ACT = rhoCol(0), RHO_CMD = rhoCol(1), BAND_LO = rhoCol(2), BAND_HI = rhoCol(3);
  var LIM_LO = rhoCol(4), LIM_HI = rhoCol(5);
  var ERR_MM = new Float64Array(N);
  for (i = 0; i < N; i++) ERR_MM[i] = ERR[i] * 1e3;

  // Point k of frame i (world coordinate c: 0 x, 1 y, 2 z).
  function pt(i, k, c) {
    return c < DIMS ? PTS[(i * NP + k) * DIMS + c] : 0;
  }

  // ---- small helpers -----------------------------------------------------------------
  function el(tag, attrs, parent) {
    var e = document.createElementNS(SVGNS, tag);
    for (var a in attrs) e.setAttribute(a, attrs[a]);
    if (parent) parent.appendChild(e);
    return e;
  }
  // Only real numbers are formatted (a null, string or non-finite value shows as "–").
  function fmt(x, d, scale) {
    return typeof x === 'number' && isFinite(x) ? (x * (scale || 1)).toFixed(d) : '–';
  }
  function niceStep(span, target) {
    var raw = span / Math.max(1, target);
    var p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  function frameAt(t) {
    // Largest i with T[i] <= t (0 before the first frame).
    var lo = 0, hi = N - 1;
    if (N === 0 || t <= T[0]) return 0;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (T[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }
  function lerp(a, b, s) {
    if (!isFinite(a)) return b;
    if (!isFinite(b)) return a;
    return a + (b - a) * s;
  }

  // ---- header ------------------------------------------------------------------------
  document.getElementById('title').textContent = D.name;
  document.getElementById('desc').textContent = D.description + ' (model ' + D.model + ')';
  (function summary() {
    var s = D.summary, box = document.getElementById('summary');
    var items = [
      ['status', typeof s.status === 'string' ? s.status : '–', ''],
      ['simulated', fmt(s.duration_s, 2), ' s'],
      ['steps', fmt(s.steps, 0), ''],
      ['real-time ×', fmt(s.realtime_factor, 0), ''],
      ['free-space RMS error', fmt(s.ee_rms_error_free_m, 3, 1e3), ' mm'],
      ['max error', fmt(s.ee_max_error_free_m, 3, 1e3), ' mm'],
      ['contact', fmt(s.contact_time_s, 2), ' s'],
      ['final |f|', fmt(s.force_final_n, 3), ' N'],
      ['force RMS error', fmt(s.force_rms_error_contact_n, 3), ' N'],
      ['max penetration', fmt(s.max_penetration_m, 2, 1e3), ' mm'],
      ['ρ seen', fmt(s.rho_min_seen, 3) + ' … ' + fmt(s.rho_max_seen, 3), ' m'],
      ['ρ violations', fmt(s.rho_violations, 0), ''],
      ['base travel', fmt(s.base_travel_m, 3), ' m']
    ];
    items.forEach(function (it) {
      var sp = document.createElement('span');
      var b = document.createElement('b');
      b.textContent = it[0] + ': ';
      sp.appendChild(b);
      sp.appendChild(document.createTextNode(String(it[1]) + it[2]));
      if (it[0] === 'status') {
        sp.id = 'status';
        if (s.status !== 'ok') {
          sp.className = 'failed';
          if (s.error) sp.appendChild(document.createTextNode(' (' + s.error + ')'));
        }
      }
      box.appendChild(sp);
    });
  })();

  // ---- robot views -------------------------------------------------------------------
  var VIEW_DEFS = D.space === 'planar_xy'
    ? [{ title: 'x–y plane (m)', a: 0, b: 1, band: 'strip' }]
    : [{ title: 'top view, x–y (m)', a: 0, b: 1, band: 'ring' },
       { title: 'side view, x–z (m)', a: 0, b: 2, band: 'none' }];
  var FP = D.footprint;
  // Footprint corners in the base frame: (along heading, lateral) for the top view; the up
  // axis is y for the planar model, z otherwise.
  function footprintPoly(i, a, b) {
    var x = BASE[i * 3], y = BASE[i * 3 + 1], th = BASE[i * 3 + 2];
    if (!isFinite(x)) return null;
    var L = FP.length / 2, W = FP.width / 2, H = FP.height / 2, c = FP.center;
    var ct = Math.cos(th), st = Math.sin(th);
    var corners = [];
    if (D.space === 'planar_xy') {
      // The cart in the vertical plane: x along the track, up = y_W.
      [[-L, -H], [L, -H], [L, H], [-L, H]].forEach(function (q) {
        corners.push([x + c[0] + q[0], c[2] + q[1]]);
      });
      return corners;
    }
    var box = [];
    [-L, L].forEach(function (u) {
      [-W, W].forEach(function (w) {
        [-H, H].forEach(function (h) {
          var bx = c[0] + u, by = c[1] + w, bz = c[2] + h;
          box.push([x + ct * bx - st * by, y + st * bx + ct * by, bz]);
        });
      });
    });
    if (b === 1) {
      // Top view: the four corners of the rectangle.
      return [box[0], box[4], box[6], box[2]].map(function (p) { return [p[a], p[b]]; });
    }
    // Side view: the bounding rectangle of the box's projection.
    var lo = Infinity, hi = -Infinity, zlo = Infinity, zhi = -Infinity;
    box.forEach(function (p) {
      lo = Math.min(lo, p[a]); hi = Math.max(hi, p[a]);
      zlo = Math.min(zlo, p[b]); zhi = Math.max(zhi, p[b]);
    });
    return [[lo, zlo], [hi, zlo], [hi, zhi], [lo, zhi]];
  }

  function bounds(a, b) {
    var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    function add(u, w) {
      if (!isFinite(u) || !isFinite(w)) return;
      lo[0] = Math.min(lo[0], u); hi[0] = Math.max(hi[0], u);
      lo[1] = Math.min(lo[1], w); hi[1] = Math.max(hi[1], w);
    }
    for (var i = 0; i < N; i++) {
      for (var k = 0; k < NP; k++) add(pt(i, k, a), pt(i, k, b));
      add(b < DIMS ? REF[i * DIMS + a] : 0, b < DIMS ? REF[i * DIMS + b] : 0);
      var fp = footprintPoly(i, a, b);
      if (fp) fp.forEach(function (p) { add(p[0], p[1]); });
    }
    if (!isFinite(lo[0])) { lo = [-1, -1]; hi = [1, 1]; }
    var span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 0.2);
    var pad = 0.08 * span;
    return [lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad];
  }

  // Mean EE coordinate c (the plane in which the walls are cut).
  function meanEe(c) {
    var s = 0, n = 0;
    for (var i = 0; i < N; i++) {
      var v = pt(i, D.ee, c);
      if (isFinite(v)) { s += v; n++; }
    }
    return n ? s / n : 0;
  }

  function clipHalfPlane(poly, na, nb, k) {
    // Keeps the part of poly with na·u + nb·w − k ≥ 0 (inside the wall).
    var out = [];
    for (var i = 0; i < poly.length; i++) {
      var p = poly[i], q = poly[(i + 1) % poly.length];
      var gp = na * p[0] + nb * p[1] - k, gq = na * q[0] + nb * q[1] - k;
      if (gp >= 0) out.push(p);
      if ((gp >= 0) !== (gq >= 0)) {
        var s = gp / (gp - gq);
        out.push([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
      }
    }
    return out;
  }

  var views = [];
  VIEW_DEFS.forEach(function (def) {
    var card = document.createElement('div');
    card.className = 'card';
    var h = document.createElement('h2');
    h.textContent = def.title;
    card.appendChild(h);
    document.getElementById('views').appendChild(card);
    var bb = bounds(def.a, def.b);
    var W = 760, PADL = 40, PADB = 22, PADR = 10, PADT = 8;
    var spanA = bb[1] - bb[0], spanB = bb[3] - bb[2];
    var Hpx = Math.min(540, Math.max(200, (W - PADL - PADR) * spanB / spanA + PADT + PADB));
    // Equal scale on both axes: widen the shorter range.
    var sx = (W - PADL - PADR) / spanA, sy = (Hpx - PADT - PADB) / spanB;
    var s = Math.min(sx, sy);
    var cA = (bb[0] + bb[1]) / 2, cB = (bb[2] + bb[3]) / 2;
    var a0 = cA - (W - PADL - PADR) / s / 2, a1 = cA + (W - PADL - PADR) / s / 2;
    var b0 = cB - (Hpx - PADT - PADB) / s / 2, b1 = cB + (Hpx - PADT - PADB) / s / 2;
    function X(u) { return PADL + (u - a0) * s; }
    function Y(w) { return Hpx - PADB - (w - b0) * s; }
    var svg = el('svg', { viewBox: '0 0 ' + W + ' ' + Math.round(Hpx), role: 'img' });
    card.appendChild(svg);
    var defs = el('defs', {}, svg);
    var pat = el('pattern', { id: 'hatch' + views.length, width: 8, height: 8, patternUnits: 'userSpaceOnUse', patternTransform: 'rotate(45)' }, defs);
    el('rect', { width: 8, height: 8, fill: '#efe4d6' }, pat);
    el('line', { x1: 0, y1: 0, x2: 0, y2: 8, stroke: '#b08a5a', 'stroke-width': 2 }, pat);
    var clip = el('clipPath', { id: 'clip' + views.length }, defs);
    el('rect', { x: PADL, y: PADT, width: W - PADL - PADR, height: Hpx - PADT - PADB }, clip);
    // Grid and axis labels.
    var grid = el('g', {}, svg);
    var step = niceStep(Math.max(a1 - a0, b1 - b0), 12);
    for (var g = Math.ceil(a0 / step) * step; g <= a1; g += step) {
      el('line', { x1: X(g), y1: PADT, x2: X(g), y2: Hpx - PADB, stroke: '#eceff3' }, grid);
      var tx = el('text', { x: X(g), y: Hpx - 6, 'text-anchor': 'middle' }, grid);
      tx.textContent = +g.toFixed(6);
    }
    for (g = Math.ceil(b0 / step) * step; g <= b1; g += step) {
      el('line', { x1: PADL, y1: Y(g), x2: W - PADR, y2: Y(g), stroke: '#eceff3' }, grid);
      var ty = el('text', { x: PADL - 4, y: Y(g) + 4, 'text-anchor': 'end' }, grid);
      ty.textContent = +g.toFixed(6);
    }
    el('rect', { x: PADL, y: PADT, width: W - PADL - PADR, height: Hpx - PADT - PADB, fill: 'none', stroke: '#c9d0d9' }, svg);
    var scene = el('g', { 'clip-path': 'url(#clip' + views.length + ')' }, svg);
    // Walls: the half-space behind each plane, cut at the mean EE height of the third axis.
    var c3 = 3 - def.a - def.b, cMean = meanEe(c3);
    D.walls.forEach(function (w) {
      var na = w.normal[def.a], nb = w.normal[def.b], nc = w.normal[c3];
      if (Math.hypot(na, nb) < 1e-9) return;
      var k = na * w.point[def.a] + nb * w.point[def.b] + nc * (w.point[c3] - cMean);
      var rect = [[a0, b0], [a1, b0], [a1, b1], [a0, b1]];
      var poly = clipHalfPlane(rect, na, nb, k);
      if (poly.length < 3) return;
      el('polygon', { points: poly.map(function (p) { return X(p[0]) + ',' + Y(p[1]); }).join(' '), fill: 'url(#hatch' + views.length + ')', stroke: 'none', opacity: 0.9 }, scene);
      var edge = [];
      for (var i = 0; i < poly.length; i++) {
        var p = poly[i];
        if (Math.abs(na * p[0] + nb * p[1] - k) < 1e-9 * (1 + Math.abs(k))) edge.push(p);
      }
      if (edge.length >= 2) el('line', { x1: X(edge[0][0]), y1: Y(edge[0][1]), x2: X(edge[1][0]), y2: Y(edge[1][1]), stroke: '#8a6a40', 'stroke-width': 2 }, scene);
    });
    // ρ band (dynamic), hard limits.
    var band = null, lim = [];
    if (def.band === 'strip') {
      band = el('rect', { y: PADT, height: Hpx - PADT - PADB, fill: '#2ca02c', opacity: 0.13 }, scene);
      lim = [0, 1].map(function () { return el('line', { y1: PADT, y2: Hpx - PADB, stroke: '#ff7f0e', 'stroke-dasharray': '6 4', 'stroke-width': 1.5 }, scene); });
    } else if (def.band === 'ring') {
      band = el('path', { fill: '#2ca02c', opacity: 0.13, 'fill-rule': 'evenodd' }, scene);
      lim = [0, 1].map(function () { return el('circle', { fill: 'none', stroke: '#ff7f0e', 'stroke-dasharray': '6 4', 'stroke-width': 1.5 }, scene); });
    }
    // Reference path (whole run) and EE path so far.
    var refPts = [];
    for (var i = 0; i < N; i++) {
      var ra = REF[i * DIMS + def.a], rb = def.b < DIMS ? REF[i * DIMS + def.b] : 0;
      if (isFinite(ra) && isFinite(rb)) refPts.push(X(ra).toFixed(1) + ',' + Y(rb).toFixed(1));
    }
    el('polyline', { points: refPts.join(' '), fill: 'none', stroke: '#8c96a3', 'stroke-width': 1.5, 'stroke-dasharray': '5 4' }, scene);
    var eePx = [];
    for (i = 0; i < N; i++) {
      var ea = pt(i, D.ee, def.a), eb = pt(i, D.ee, def.b);
      eePx.push(isFinite(ea) && isFinite(eb) ? X(ea).toFixed(1) + ',' + Y(eb).toFixed(1) : null);
    }
    var eePath = el('polyline', { fill: 'none', stroke: '#1f77b4', 'stroke-width': 2 }, scene);
    var foot = el('polygon', { fill: '#dfe4ea', stroke: '#6b7785', 'stroke-width': 1.5 }, scene);
    var links = el('path', { fill: 'none', stroke: '#34495e', 'stroke-width': 5, 'stroke-linecap': 'round', 'stroke-linejoin': 'round' }, scene);
    var joints = [];
    for (var k = 0; k < NP; k++) {
      if (k === D.ee) continue;
      joints.push([k, el('circle', { r: 3.5, fill: '#fff', stroke: '#34495e', 'stroke-width': 1.5 }, scene)]);
    }
    var refDot = el('circle', { r: 4, fill: 'none', stroke: '#6b7785', 'stroke-width': 1.5 }, scene);
    var arrow = el('g', {}, scene);
    var arrowLine = el('line', { stroke: '#c2185b', 'stroke-width': 3 }, arrow);
    var arrowHead = el('polygon', { fill: '#c2185b' }, arrow);
    var arrowText = el('text', { 'font-weight': 600 }, arrow);
    arrowText.style.fill = '#c2185b';
    var eeDot = el('circle', { r: 5, fill: '#d62728', stroke: '#fff', 'stroke-width': 1.5 }, scene);
    var span = Math.max(a1 - a0, b1 - b0);
    // The legend of the view's marks.
    var vlegend = document.createElement('div');
    vlegend.className = 'legend';
    [['links and joints', '#34495e'], ['base footprint', '#6b7785'], ['end-effector path', '#1f77b4'],
     ['end-effector', '#d62728'], ['reference', '#8c96a3'], ['wall', '#8a6a40'], ['contact force', '#c2185b'],
     ['ρ band', '#2ca02c'], ['ρ limits', '#ff7f0e']].forEach(function (it) {
      var sp = document.createElement('span');
      var sw = document.createElement('span');
      sw.className = 'sw';
      sw.style.background = it[1];
      sp.appendChild(sw);
      sp.appendChild(document.createTextNode(it[0]));
      vlegend.appendChild(sp);
    });
    card.appendChild(vlegend);
    views.push({
      def: def, X: X, Y: Y, s: s, span: span, band: band, lim: lim, eePx: eePx, eePath: eePath,
      foot: foot, links: links, joints: joints, refDot: refDot, arrow: arrow, arrowLine: arrowLine,
      arrowHead: arrowHead, arrowText: arrowText, eeDot: eeDot, lastPath: -1
    });
  });

  // ---- time-series charts ------------------------------------------------------------
  var charts = [];
  function chart(title, series, opts) {
    var card = document.createElement('div');
    card.className = 'card';
    var h = document.createElement('h2');
    h.textContent = title;
    card.appendChild(h);
    (opts.parent || document.getElementById('charts')).appendChild(card);
    var W = 560, H = 190, L = 46, R = 8, TP = 6, B = 20;
    var lo = Infinity, hi = -Infinity;
    function scan(a) {
      for (var i = 0; i < a.length; i++) if (isFinite(a[i]) && Math.abs(a[i]) < 1e6) { lo = Math.min(lo, a[i]); hi = Math.max(hi, a[i]); }
    }
    series.forEach(function (s) { scan(s.v); if (s.lo) { scan(s.lo); scan(s.hi); } });
    if (opts.band) { scan(opts.band[0]); scan(opts.band[1]); }
    if (opts.zero) { lo = Math.min(lo, 0); hi = Math.max(hi, 0); }
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
    var pad = 0.06 * (hi - lo);
    lo -= pad; hi += pad;
    var t1 = Math.max(DURATION, 1e-9);
    function X(t) { return L + (t / t1) * (W - L - R); }
    function Y(v) { return H - B - (v - lo) / (hi - lo) * (H - TP - B); }
    var svg = el('svg', { viewBox: '0 0 ' + W + ' ' + H, role: 'img' });
    card.appendChild(svg);
    var ys = niceStep(hi - lo, 4);
    for (var g = Math.ceil(lo / ys) * ys; g <= hi; g += ys) {
      el('line', { x1: L, x2: W - R, y1: Y(g), y2: Y(g), stroke: '#eceff3' }, svg);
      el('text', { x: L - 4, y: Y(g) + 4, 'text-anchor': 'end' }, svg).textContent = +g.toFixed(6);
    }
    var xs = niceStep(t1, 8);
    for (g = 0; g <= t1 + 1e-9; g += xs) {
      el('text', { x: X(g), y: H - 5, 'text-anchor': 'middle' }, svg).textContent = +g.toFixed(6);
    }
    el('text', { x: L - 4, y: H - 5, 'text-anchor': 'end' }, svg).textContent = 't (s)';
    el('rect', { x: L, y: TP, width: W - L - R, height: H - TP - B, fill: 'none', stroke: '#c9d0d9' }, svg);
    function drawable(v) { return isFinite(v) && Math.abs(v) < 1e6; }
    // The line through the frames' values; with bucket extremes (lo, hi) through each
    // frame's minimum and maximum instead, so that no peak between frames is lost.
    function path(a, lo, hi) {
      var d = '', pen = false;
      for (var i = 0; i < N; i++) {
        var x = X(T[i]).toFixed(1);
        if (lo && drawable(lo[i]) && drawable(hi[i])) {
          d += (pen ? 'L' : 'M') + x + ' ' + Y(lo[i]).toFixed(1) + 'L' + x + ' ' + Y(hi[i]).toFixed(1);
          pen = true;
          continue;
        }
        var v = a[i];
        if (!drawable(v)) { pen = false; continue; }
        d += (pen ? 'L' : 'M') + x + ' ' + Y(v).toFixed(1);
        pen = true;
      }
      return d;
    }
    if (opts.band) {
      var top = [], bot = [];
      for (var i = 0; i < N; i++) {
        if (isFinite(opts.band[0][i]) && isFinite(opts.band[1][i])) {
          top.push(X(T[i]).toFixed(1) + ',' + Y(opts.band[1][i]).toFixed(1));
          bot.push(X(T[i]).toFixed(1) + ',' + Y(opts.band[0][i]).toFixed(1));
        }
      }
      el('polygon', { points: top.concat(bot.reverse()).join(' '), fill: '#2ca02c', opacity: 0.15 }, svg);
    }
    var legend = document.createElement('div');
    legend.className = 'legend';
    if (opts.band) series = [{ label: 'band', color: '#2ca02c', v: new Float64Array(0), swatchOnly: true }].concat(series);
    series.forEach(function (s) {
      if (!s.swatchOnly) el('path', { d: path(s.v, s.lo, s.hi), fill: 'none', stroke: s.color, 'stroke-width': s.w || 1.6, 'stroke-dasharray': s.dash || 'none' }, svg);
      if (s.noLegend) return;
      var it = document.createElement('span');
      var sw = document.createElement('span');
      sw.className = 'sw';
      sw.style.background = s.color;
      it.appendChild(sw);
      it.appendChild(document.createTextNode(s.label));
      legend.appendChild(it);
    });
    card.appendChild(legend);
    var cursor = el('line', { y1: TP, y2: H - B, stroke: '#d62728', 'stroke-width': 1.5 }, svg);
    svg.addEventListener('click', function (ev) {
      var r = svg.getBoundingClientRect();
      var x = (ev.clientX - r.left) / r.width * W;
      seek((x - L) / (W - L - R) * t1);
    });
    svg.style.cursor = 'crosshair';
    charts.push({ cursor: cursor, X: X });
  }
  chart('ρ (m): actual, commanded, band and hard limits', [
    { label: 'ρ actual', v: RHO_ACT, color: '#1f77b4', w: 2 },
    { label: 'ρ commanded', v: RHO_CMD, color: '#9467bd', dash: '4 3' },
    { label: 'ρ limits', v: LIM_LO, color: '#ff7f0e', dash: '6 4' },
    { label: '', v: LIM_HI, color: '#ff7f0e', dash: '6 4', noLegend: true }
  ], { band: [BAND_LO, BAND_HI] });
  chart('contact force (N): |f|, measured |f| and |f_d|', [
    { label: '|f| (true)', v: FN, lo: F_LO, hi: F_HI, color: '#c2185b', w: 2 },
    { label: '|f| (measured)', v: FMN, lo: FM_LO.length === N ? FM_LO : null, hi: FM_HI.length === N ? FM_HI : null, color: '#ef8a17', w: 1 },
    { label: '|f_d| (desired)', v: FDN, color: '#2c3e50', dash: '5 3' }
  ], { zero: true });
  chart('end-effector error |p_WE − p_ref| (mm)', [
    { label: 'EE error', v: ERR_MM, lo: ERR_LO_MM, hi: ERR_HI_MM, color: '#1f77b4', w: 1.6 }
  ], { zero: true });

  // Joint space (q, v and the command per coordinate), shown with the "joint space" switch.
  var NQ = D.jq && N > 0 ? Math.floor(D.jq.length / N) : 0;
  if (NQ > 0 && D.jv && D.ju && D.jv.length === NQ * N && D.ju.length === NQ * N) {
    var JQ = decode(D.jq, U.pos), JV = decode(D.jv, U.pos), JU = decode(D.ju, U.force);
    var joints = document.createElement('div');
    joints.id = 'joints';
    joints.hidden = true;
    document.getElementById('charts').appendChild(joints);
    var PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
    var col = function (a, k) {
      var out = new Float64Array(N);
      for (var i = 0; i < N; i++) out[i] = a[i * NQ + k];
      return out;
    };
    var perJoint = function (a, name) {
      var out = [];
      for (var k = 0; k < NQ; k++) out.push({ label: name + k, v: col(a, k), color: PALETTE[k % PALETTE.length], w: 1.3 });
      return out;
    };
    var ul = String(D.ju_label || 'u');
    chart('joint positions q (rad, m)', perJoint(JQ, 'q'), { parent: joints });
    chart('joint velocities v (rad/s, m/s)', perJoint(JV, 'v'), { parent: joints, zero: true });
    chart('command ' + ul + (ul === 'tau' ? ' (N·m, N)' : ' (rad/s, m/s)'), perJoint(JU, ul), { parent: joints, zero: true });
    var sw = document.createElement('label');
    sw.title = 'show the joint-space charts (q, v, command)';
    var box = document.createElement('input');
    box.type = 'checkbox';
    box.id = 'joint-space';
    sw.appendChild(box);
    sw.appendChild(document.createTextNode(' joint space'));
    document.getElementById('controls').insertBefore(sw, document.getElementById('keys'));
    box.addEventListener('change', function () {
      joints.hidden = !box.checked;
      box.blur();
    });
  }

  var readout = document.createElement('div');
  readout.id = 'readout';
  readout.className = 'card';
  document.getElementById('charts').appendChild(readout);

  // ---- state and drawing -------------------------------------------------------------
  var state = { t: 0, playing: false, speed: 1, ee: [NaN, NaN, NaN], frame: 0 };
  var cur = new Float64Array(NP * 3);

  function draw() {
    var t = state.t;
    var i = frameAt(t);
    var j = Math.min(i + 1, N - 1);
    var sIJ = (j > i && T[j] > T[i]) ? Math.min(1, Math.max(0, (t - T[i]) / (T[j] - T[i]))) : 0;
    state.frame = i;
    for (var k = 0; k < NP; k++) {
      for (var c = 0; c < 3; c++) cur[k * 3 + c] = lerp(pt(i, k, c), pt(j, k, c), sIJ);
    }
    state.ee = [cur[D.ee * 3], cur[D.ee * 3 + 1], cur[D.ee * 3 + 2]];
    var near = sIJ < 0.5 ? i : j;
    var rc = [0, 1, 2].map(function (c) { return c < DIMS ? lerp(RC[i * DIMS + c], RC[j * DIMS + c], sIJ) : 0; });
    var bLo = lerp(BAND_LO[i], BAND_LO[j], sIJ), bHi = lerp(BAND_HI[i], BAND_HI[j], sIJ);
    var lLo = lerp(LIM_LO[i], LIM_LO[j], sIJ), lHi = lerp(LIM_HI[i], LIM_HI[j], sIJ);
    var fv = [0, 1, 2].map(function (c) { return c < DIMS ? lerp(F[i * DIMS + c], F[j * DIMS + c], sIJ) : 0; });
    var fmag = Math.hypot(fv[0], fv[1], fv[2]);
    views.forEach(function (v) {
      var a = v.def.a, b = v.def.b, X = v.X, Y = v.Y;
      var P = function (k) { return [X(cur[k * 3 + a]), Y(cur[k * 3 + b])]; };
      var d = '';
      D.segments.forEach(function (sg) {
        var p = P(sg[0]), q = P(sg[1]);
        if (isFinite(p[0] + p[1] + q[0] + q[1])) d += 'M' + p[0].toFixed(1) + ' ' + p[1].toFixed(1) + 'L' + q[0].toFixed(1) + ' ' + q[1].toFixed(1);
      });
      v.links.setAttribute('d', d);
      v.joints.forEach(function (jk) {
        var p = P(jk[0]);
        jk[1].setAttribute('cx', isFinite(p[0]) ? p[0] : -99);
        jk[1].setAttribute('cy', isFinite(p[1]) ? p[1] : -99);
      });
      var e = P(D.ee);
      v.eeDot.setAttribute('cx', isFinite(e[0]) ? e[0] : -99);
      v.eeDot.setAttribute('cy', isFinite(e[1]) ? e[1] : -99);
      var fp = footprintPoly(near, a, b);
      v.foot.setAttribute('points', fp ? fp.map(function (p) { return X(p[0]).toFixed(1) + ',' + Y(p[1]).toFixed(1); }).join(' ') : '');
      if (v.lastPath !== i) {
        var pts = [];
        for (var m = 0; m <= i; m++) if (v.eePx[m] !== null) pts.push(v.eePx[m]);
        v.eePath.setAttribute('points', pts.join(' '));
        v.lastPath = i;
      }
      var ra = lerp(REF[i * DIMS + a], REF[j * DIMS + a], sIJ);
      var rb = b < DIMS ? lerp(REF[i * DIMS + b], REF[j * DIMS + b], sIJ) : 0;
      v.refDot.setAttribute('cx', isFinite(ra) ? X(ra) : -99);
      v.refDot.setAttribute('cy', isFinite(rb) ? Y(rb) : -99);
      if (v.def.band === 'strip') {
        var x0 = X(rc[0] + bLo), x1 = X(rc[0] + bHi);
        v.band.setAttribute('x', Math.min(x0, x1));
        v.band.setAttribute('width', isFinite(x1 - x0) ? Math.abs(x1 - x0) : 0);
        [lLo, lHi].forEach(function (l, n) {
          var xl = X(rc[0] + l);
          v.lim[n].setAttribute('x1', isFinite(xl) ? xl : -99);
          v.lim[n].setAttribute('x2', isFinite(xl) ? xl : -99);
        });
      } else if (v.def.band === 'ring') {
        var cx = X(rc[a]), cy = Y(rc[b]);
        var circ = function (r) {
          r = Math.max(0, r * v.s);
          return 'M' + (cx - r) + ' ' + cy + 'a' + r + ' ' + r + ' 0 1 0 ' + (2 * r) + ' 0a' + r + ' ' + r + ' 0 1 0 ' + (-2 * r) + ' 0Z';
        };
        v.band.setAttribute('d', isFinite(cx + cy + bLo + bHi) ? circ(bHi) + circ(bLo) : '');
        [lLo, lHi].forEach(function (l, n) {
          var ok = isFinite(cx + cy + l) && Math.abs(l) < 1e3;
          v.lim[n].setAttribute('cx', ok ? cx : -99);
          v.lim[n].setAttribute('cy', ok ? cy : -99);
          v.lim[n].setAttribute('r', ok ? Math.max(0, l * v.s) : 0);
        });
      }
      // Contact force: an arrow from the EE along f (the force on the wall).
      var fa = fv[a], fb = b < DIMS ? fv[b] : 0, fl = Math.hypot(fa, fb);
      if (fmag > 1e-3 && FMAX > 0 && fl > 1e-6 * fmag && isFinite(e[0] + e[1])) {
        var len = 0.14 * v.span * v.s * Math.min(1, fmag / FMAX) + 10;
        var ux = fa / fl, uy = -fb / fl;
        var ex = e[0] + ux * len, ey = e[1] + uy * len;
        v.arrowLine.setAttribute('x1', e[0]); v.arrowLine.setAttribute('y1', e[1]);
        v.arrowLine.setAttribute('x2', ex - ux * 8); v.arrowLine.setAttribute('y2', ey - uy * 8);
        v.arrowHead.setAttribute('points', [ex, ey, ex - ux * 11 - uy * 6, ey - uy * 11 + ux * 6, ex - ux * 11 + uy * 6, ey - uy * 11 - ux * 6].join(','));
        // The label on the side of the EE away from the arrow (stays inside the view).
        v.arrowText.setAttribute('x', e[0] - ux * 10);
        v.arrowText.setAttribute('y', e[1] - uy * 10 - 8);
        v.arrowText.setAttribute('text-anchor', ux > 0.3 ? 'end' : ux < -0.3 ? 'start' : 'middle');
        v.arrowText.textContent = fmt(fmag, 2) + ' N';
        v.arrow.setAttribute('visibility', 'visible');
      } else {
        v.arrow.setAttribute('visibility', 'hidden');
      }
    });
    charts.forEach(function (c) {
      var x = c.X(Math.max(0, Math.min(t, DURATION)));
      c.cursor.setAttribute('x1', x);
      c.cursor.setAttribute('x2', x);
    });
    slider.value = t;
    clock.textContent = 't = ' + fmt(t, 3) + ' s / ' + fmt(DURATION, 2) + ' s · frame ' + (i + 1) + '/' + N;
    var bx = BASE[near * 3], by = BASE[near * 3 + 1], bt = BASE[near * 3 + 2];
    readout.textContent = 'ρ = ' + fmt(lerp(RHO_ACT[i], RHO_ACT[j], sIJ), 3) + ' m (band ' + fmt(bLo, 2) + ' … ' + fmt(bHi, 2) +
      ')   |f| = ' + fmt(fmag, 2) + ' N (measured ' + fmt(lerp(FMN[i], FMN[j], sIJ), 2) + ' N)   |f_d| = ' + fmt(lerp(FDN[i], FDN[j], sIJ), 2) +
      ' N   EE error = ' + fmt(lerp(ERR_MM[i], ERR_MM[j], sIJ), 3) + ' mm   base (' + fmt(bx, 3) + ', ' + fmt(by, 3) + ') m, θ = ' + fmt(bt, 3) + ' rad' +
      (CONTACT[near] ? '   in contact' : '');
  }

  // ---- controls ----------------------------------------------------------------------
  var playBtn = document.getElementById('play');
  var slider = document.getElementById('slider');
  var clock = document.getElementById('clock');
  var speedSel = document.getElementById('speed');
  SPEEDS.forEach(function (s) {
    var o = document.createElement('option');
    o.value = s;
    o.textContent = s + '×';
    speedSel.appendChild(o);
  });
  speedSel.value = '1';
  slider.max = DURATION;

  function seek(t) {
    t = Number(t);
    if (!isFinite(t)) t = 0;
    state.t = Math.max(0, Math.min(DURATION, t));
    draw();
    return state.t;
  }
  var lastTs = null;
  function tick(ts) {
    if (!state.playing) { lastTs = null; return; }
    if (lastTs !== null) {
      var t = state.t + (ts - lastTs) / 1000 * state.speed;
      if (t >= DURATION) { t = DURATION; setPlaying(false); }
      seek(t);
    }
    lastTs = ts;
    if (state.playing) requestAnimationFrame(tick);
  }
  function setPlaying(p) {
    if (p && state.t >= DURATION) seek(0);
    var was = state.playing;
    state.playing = !!p && N > 1;
    playBtn.textContent = state.playing ? 'Pause' : 'Play';
    if (state.playing && !was) { lastTs = null; requestAnimationFrame(tick); }
  }
  function setSpeed(s) {
    var best = 0;
    SPEEDS.forEach(function (v, k) { if (Math.abs(Math.log(v / s)) < Math.abs(Math.log(SPEEDS[best] / s))) best = k; });
    state.speed = SPEEDS[best];
    speedSel.value = String(state.speed);
    return state.speed;
  }
  function stepSpeed(n) {
    var k = SPEEDS.indexOf(state.speed);
    return setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, k + n))]);
  }
  function step(n) {
    var i = frameAt(state.t + 1e-9);
    if (n < 0 && T[i] < state.t - 1e-9) n += 1; // between frames: back to the frame before
    return seek(T[Math.max(0, Math.min(N - 1, i + n))]);
  }
  playBtn.addEventListener('click', function () { setPlaying(!state.playing); });
  document.getElementById('prev').addEventListener('click', function () { setPlaying(false); step(-1); });
  document.getElementById('next').addEventListener('click', function () { setPlaying(false); step(1); });
  // The menu gives the focus back, so that the keys (space, arrows, +/-) keep working.
  speedSel.addEventListener('change', function () { setSpeed(Number(speedSel.value)); speedSel.blur(); });
  slider.addEventListener('input', function () { seek(Number(slider.value)); });
  document.addEventListener('keydown', function (ev) {
    if (ev.target && ev.target.tagName === 'SELECT') return;
    var k = ev.key;
    if (k === ' ' || k === 'Spacebar') { setPlaying(!state.playing); }
    else if (k === 'ArrowRight') { setPlaying(false); step(1); }
    else if (k === 'ArrowLeft') { setPlaying(false); step(-1); }
    else if (k === '+' || k === '=') { stepSpeed(1); }
    else if (k === '-' || k === '_') { stepSpeed(-1); }
    else if (k === 'Home') { seek(0); }
    else if (k === 'End') { setPlaying(false); seek(DURATION); }
    else return;
    ev.preventDefault();
  });

  seek(0);

  // The page's interface for tests and scripts.
  window.mmReplay = {
    duration: DURATION,
    frames: N,
    frameTimes: function () { return Array.prototype.slice.call(T); },
    names: D.names.slice(),
    seek: seek,
    time: function () { return state.t; },
    frame: function () { return state.frame; },
    ee: function () { return state.ee.slice(); },
    get playing() { return state.playing; },
    get speed() { return state.speed; },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    setSpeed: setSpeed,
    step: step,
    data: D
  };
})();
