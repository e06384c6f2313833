'use strict';
window.addEventListener('error', function (e) { document.title = 'error: ' + e.message; });
(function () {
  var $ = function (id) { return document.getElementById(id); };
  var each = function (sel, f) { Array.prototype.forEach.call(document.querySelectorAll(sel), f); };
  var cfg = JSON.parse($('config').textContent);
  var W = cfg.width, H = cfg.height;

  // Linear RGB, little-endian f32, base64 (see report.rs).
  var data = {};
  each('script.pixels', function (s) {
    var bin = atob(s.textContent.trim());
    var dv = new DataView(new ArrayBuffer(bin.length));
    for (var i = 0; i < bin.length; i++) dv.setUint8(i, bin.charCodeAt(i));
    var f = new Float32Array(bin.length / 4);
    for (var j = 0; j < f.length; j++) f[j] = dv.getFloat32(4 * j, true);
    data[s.getAttribute('data-img')] = f;
  });

  // The display transform of src/image/tonemap.rs: v·2^exposure, tone map, clamp, encoding.
  var display = { exposure: cfg.display.exposure, tonemap: cfg.display.tonemap, encoding: cfg.display.encoding };
  function code(v, scale) {
    var x = v * scale, t;
    if (display.tonemap === 'reinhard') { x = Math.max(x, 0); t = x / (1 + x); }
    else if (display.tonemap === 'aces') { x = Math.max(x, 0); t = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14); }
    else t = x;
    if (isNaN(t)) t = 0;
    t = Math.min(Math.max(t, 0), 1);
    if (display.encoding === 'srgb') t = t <= 0.0031308 ? 12.92 * t : 1.055 * Math.pow(t, 1 / 2.4) - 0.055;
    return Math.round(t * 255);
  }
  function draw() {
    var scale = Math.pow(2, display.exposure), drawn = 0;
    each('canvas.render', function (c) {
      var f = data[c.getAttribute('data-img')];
      if (!f || f.length !== 3 * W * H) return;
      var ctx = c.getContext('2d'), im = ctx.createImageData(W, H), d = im.data;
      for (var i = 0, n = W * H; i < n; i++) {
        d[4 * i] = code(f[3 * i], scale);
        d[4 * i + 1] = code(f[3 * i + 1], scale);
        d[4 * i + 2] = code(f[3 * i + 2], scale);
        d[4 * i + 3] = 255;
      }
      ctx.putImageData(im, 0, 0);
      drawn++;
    });
    document.body.setAttribute('data-drawn', drawn);
    document.body.setAttribute('data-display', display.encoding + ' ' + display.tonemap + ' ' + display.exposure);
  }

  // The switch: two presets, or an exposure (sRGB) with a tone map.
  var mode, ev = $('ev'), evValue = $('ev-value'), tonemap = $('tonemap'), exposureControls = document.querySelector('.exposure-controls');
  var presets = { linear: 'linear', srgb: 'srgb' };
  function setMode(m) {
    mode = m;
    if (m in presets) { display.exposure = 0; display.tonemap = 'clamp'; display.encoding = presets[m]; }
    each('input[name=display]', function (r) { r.checked = r.value === m; });
    ev.value = display.exposure; evValue.textContent = display.exposure; tonemap.value = display.tonemap;
    ev.disabled = tonemap.disabled = m !== 'exposure';
    exposureControls.setAttribute('aria-disabled', m !== 'exposure');
    draw();
  }
  each('input[name=display]', function (r) {
    r.addEventListener('change', function () {
      if (r.value === 'exposure') display.encoding = 'srgb';
      setMode(r.value);
    });
  });
  ev.addEventListener('input', function () { display.exposure = +ev.value; setMode('exposure'); });
  tonemap.addEventListener('change', function () { display.tonemap = tonemap.value; setMode('exposure'); });
  var d0 = cfg.display;
  setMode(d0.exposure === 0 && d0.tonemap === 'clamp' ? d0.encoding : 'exposure');

  // Zoom: one image pixel per CSS pixel times the factor; each picture scrolls on its own.
  var zoom = $('zoom');
  function applyZoom() {
    var z = zoom.value;
    each('.view', function (v) {
      v.classList.toggle('zoomed', z !== 'fit');
      Array.prototype.forEach.call(v.querySelectorAll('.px'), function (el) {
        el.style.width = z === 'fit' ? '' : (z * W) + 'px';
      });
    });
  }
  zoom.addEventListener('change', applyZoom);

  // The probe: the pixel under the pointer in every picture (they share one pixel grid).
  var probe = $('probe');
  probe.classList.add('empty');
  function fmt(v) { return v !== 0 && Math.abs(v) < 1e-3 ? v.toExponential(2) : v.toFixed(4); }
  function put(id, rgb) {
    var el = $(id);
    el.textContent = rgb.map(fmt).join(' ');
    el.setAttribute('data-rgb', rgb.join(' '));
  }
  function probeAt(x, y) {
    var i = 3 * (y * W + x), l = data['local-hdr'], g = data.global;
    var lv = [l[i], l[i + 1], l[i + 2]], gv = [g[i], g[i + 1], g[i + 2]];
    probe.classList.remove('empty');
    $('probe-xy').textContent = 'x ' + x + ', y ' + y;
    probe.setAttribute('data-x', x); probe.setAttribute('data-y', y);
    put('probe-local', lv); put('probe-global', gv);
    put('probe-diff', lv.map(function (v, k) { return v - gv[k]; }));
  }
  function onPointer(e) {
    var el = e.target;
    if (!el.classList || !el.classList.contains('px')) return;
    var r = el.getBoundingClientRect();
    var x = Math.floor((e.clientX - r.left) / r.width * W), y = Math.floor((e.clientY - r.top) / r.height * H);
    if (x >= 0 && y >= 0 && x < W && y < H) probeAt(x, y);
  }
  document.addEventListener('mousemove', onPointer);
  document.addEventListener('pointerdown', onPointer);

  // Before/after slider and the A/B toggle.
  var ab = $('ab'), top = ab.querySelector('.top'), pos = $('pos'), abLabel = $('ab-label');
  function show(what) {
    ab.setAttribute('data-showing', what);
    top.style.visibility = what === 'global' ? 'hidden' : 'visible';
    top.style.clipPath = what === 'split' ? 'inset(0 ' + (100 - pos.value) + '% 0 0)' : 'none';
    abLabel.textContent = what === 'split' ? 'Left of the cut: local; right: global.'
      : what === 'local' ? 'A: local.' : 'B: global.';
  }
  pos.addEventListener('input', function () { show('split'); });
  each('button[data-show]', function (b) {
    b.addEventListener('click', function () { show(b.getAttribute('data-show')); });
  });
  document.addEventListener('keydown', function (e) {
    if (e.ctrlKey || e.metaKey || e.altKey || /^(INPUT|SELECT|TEXTAREA)$/.test(e.target.tagName) && e.target.type !== 'range') return;
    var k = e.key.toLowerCase();
    if (k === 'a') show('local');
    else if (k === 'b') show('global');
    else if (k === 's') show('split');
    else if (k === ' ') { show(ab.getAttribute('data-showing') === 'local' ? 'global' : 'local'); e.preventDefault(); }
  });
  show('split');

  window.addEventListener('load', function () {
    var bad = Array.prototype.filter.call(document.images, function (i) {
      return !(i.complete && i.naturalWidth > 0);
    });
    var canvases = document.querySelectorAll('canvas.render').length;
    var drawn = +document.body.getAttribute('data-drawn');
    document.body.setAttribute('data-decoded', document.images.length - bad.length);
    if (document.title.indexOf('error') !== 0) {
      document.title = bad.length > 0 ? 'broken images: ' + bad.length
        : drawn !== canvases ? 'undrawn canvases: ' + (canvases - drawn) : 'ok';
    }
  });
})();
