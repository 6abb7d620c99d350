// pcube view's page: the controls, the request loop and the statistics.
//
// The request loop keeps at most one frame request in flight and, when it returns, asks for
// the newest state: inputs that came meanwhile are folded into one request, never queued.
// While the input moves (a drag, a slider, a wheel within REST_MS) it asks for the reduced
// image (preview=1: each side / 4); once the input rests, for the full one.
'use strict';

(() => {
  const REST_MS = 150;            // input older than this is at rest: the full image is asked for
  const DEGREES_PER_PIXEL = 0.4;  // drag rotation
  const $ = (id) => document.getElementById(id);

  let info = null;                // GET /api/info
  let start = null;               // the command line's view: what Reset returns to
  const state = {};               // what the page shows: iso, azimuth, elevation, zoom, filter, roots, camera, size, threads
  let drag = null;                // {x, y, azimuth, elevation} while a pointer drags
  let lastInput = 0;              // performance.now() of the newest input
  let inFlight = false;
  let shownKey = '';              // the query of the image on screen (or of the error shown)
  let restTimer = 0;
  let fullUrl = null, shownUrl = null;  // object URLs: the last full image (Save PNG) and the one on screen
  const shownTimes = [];          // when the recent images appeared (images / s)

  // The exported state, read by the browser test (tools/view/tests).
  const viewer = {
    framesShown: 0, fullFramesShown: 0, previewsShown: 0, errors: 0, lastStats: null, lastLatencyMs: 0, state,
    idle: () => !inFlight && resting() && shownKey === query(false),
  };
  window.pcubeViewer = viewer;

  const number = (x) => String(Math.round(x * 1e6) / 1e6);

  function query(preview) {
    const p = new URLSearchParams();
    p.set('iso', number(state.iso));
    p.set('azimuth', number(state.azimuth));
    p.set('elevation', number(state.elevation));
    p.set('zoom', number(state.zoom));
    p.set('size', state.size);
    p.set('filter', state.filter);
    p.set('roots', state.roots);
    p.set('camera', state.camera);
    p.set('threads', state.threads);
    p.set('preview', preview ? '1' : '0');
    return p.toString();
  }

  const resting = () => !drag && performance.now() - lastInput >= REST_MS;

  function changed() {
    lastInput = performance.now();
    clearTimeout(restTimer);
    restTimer = setTimeout(pump, REST_MS + 5);
    showView();
    pump();
  }

  async function pump() {
    if (inFlight) return;
    const key = query(!resting());
    if (key === shownKey) return;
    inFlight = true;
    const inputAt = lastInput, sentAt = performance.now();
    try {
      const response = await fetch('/api/frame?' + key, { cache: 'no-store' });
      if (!response.ok) {
        showError(await response.text());
        viewer.errors++;
      } else {
        const stats = JSON.parse(response.headers.get('X-Pcube-Stats'));
        const url = URL.createObjectURL(await response.blob());
        await show(url);
        if (shownUrl && shownUrl !== fullUrl) URL.revokeObjectURL(shownUrl);
        shownUrl = url;
        if (!stats.preview) {
          if (fullUrl && fullUrl !== url) URL.revokeObjectURL(fullUrl);
          fullUrl = url;
          $('save').href = url;
          $('command').textContent = stats.command;
          viewer.fullFramesShown++;
        } else {
          viewer.previewsShown++;
        }
        showError('');
        viewer.lastLatencyMs = performance.now() - (inputAt || sentAt);
        showStats(stats, viewer.lastLatencyMs);
        viewer.framesShown++;
        viewer.lastStats = stats;
      }
      shownKey = key;
    } catch (e) {
      showError('no answer from the pcube view server (' + e.message + ')');
      viewer.errors++;
      shownKey = key;
    } finally {
      inFlight = false;
    }
    pump();
  }

  function show(url) {
    const img = $('frame');
    return new Promise((resolve, reject) => {
      img.onload = resolve;
      img.onerror = () => reject(new Error('the image did not decode'));
      img.src = url;
    });
  }

  function showStats(s, latency) {
    const now = performance.now();
    shownTimes.push(now);
    while (shownTimes.length > 1 && now - shownTimes[0] > 2000) shownTimes.shift();
    const rate = shownTimes.length > 1 ? (shownTimes.length - 1) / ((now - shownTimes[0]) / 1000) : 0;
    $('stat-frame').textContent = s.frame_ms.toFixed(1) + ' ms';
    $('stat-latency').textContent = latency.toFixed(0) + ' ms';
    $('stat-rate').textContent = rate ? rate.toFixed(1) : '–';
    $('stat-image').textContent = s.width + '×' + s.height + (s.preview ? ' (preview)' : '');
    $('stat-rays').textContent = s.relevant_rays.toLocaleString('en');
    $('stat-pairs').textContent = s.ray_cube_pairs.toLocaleString('en');
    $('stat-kernel').textContent = s.kernel;
    $('stat-walk').textContent = s.walk;
    $('stat-threads').textContent = s.threads;
  }

  function showError(message) { $('error').textContent = message; }

  function showView() {
    $('view-readout').textContent =
      'azimuth ' + state.azimuth.toFixed(1) + '°, elevation ' + state.elevation.toFixed(1) + '°, zoom ' + state.zoom.toFixed(2);
    // The image keeps its on-screen size whatever the resolution of the frame in it (a preview is scaled up).
    const [w, h] = state.size.split('x').map(Number);
    const img = $('frame');
    img.style.width = w + 'px';
    img.style.aspectRatio = w + ' / ' + (h || w);
  }

  function setIso(v, from) {
    if (!Number.isFinite(v)) return;
    state.iso = Math.min(info.max, Math.max(info.min, v));
    if (from !== 'slider') $('iso-slider').value = state.iso;
    if (from !== 'number') $('iso-number').value = number(state.iso);
    changed();
  }

  // The server's bins, merged so that each drawn bar is a value range the data can hold (integer
  // samples: one bar per integer when there are fewer integers than bins).
  function histogramBars() {
    const h = info.histogram, span = info.max - info.min;
    const count = info.integer_samples && span + 1 < h.length ? span + 1 : h.length;
    const bars = new Array(count).fill(0);
    for (let i = 0; i < h.length; ++i) {
      const value = info.min + ((i + 0.5) / h.length) * span;
      bars[Math.min(count - 1, Math.floor(((value - info.min) / (span || 1)) * count))] += h[i];
    }
    return bars;
  }

  function drawHistogram() {
    const canvas = $('histogram'), g = canvas.getContext('2d');
    const bars = histogramBars(), n = bars.length;
    let top = 0;
    for (const c of bars) top = Math.max(top, Math.log1p(c));
    g.clearRect(0, 0, canvas.width, canvas.height);
    g.fillStyle = '#4a6f96';
    const base = canvas.height - 18;  // the slider sits below
    for (let i = 0; i < n; ++i) {
      if (!bars[i]) continue;
      const x0 = Math.floor((i / n) * canvas.width), x1 = Math.max(x0 + 1, Math.floor(((i + 1) / n) * canvas.width));
      const bar = (Math.log1p(bars[i]) / top) * base;
      g.fillRect(x0, base - bar, x1 - x0, bar);
    }
  }

  function fillSelect(id, values, labels) {
    const select = $(id);
    select.replaceChildren(...values.map((v, i) => new Option(labels ? labels[i] : v, v)));
  }

  function setControls() {
    for (const id of ['filter', 'roots', 'camera', 'size', 'threads']) $(id).value = state[id];
    $('iso-slider').value = state.iso;
    $('iso-number').value = number(state.iso);
  }

  function reset() {
    Object.assign(state, start);
    setControls();
    changed();
  }

  async function init() {
    const response = await fetch('/api/info', { cache: 'no-store' });
    info = await response.json();
    const d = info.dims;
    $('volume').textContent = info.input + ' — ' + d.join('×') + ' ' + info.type + ', values ' + number(info.min) + ' … ' +
      number(info.max) + ' (isovalue: ' + info.iso_source + ')';
    const s = info.start;
    const startSize = s.width === s.height ? String(s.width) : s.width + 'x' + s.height;
    start = {
      iso: s.iso, azimuth: s.azimuth, elevation: s.elevation, zoom: s.zoom, filter: s.filter, roots: s.roots,
      camera: s.camera, size: startSize, threads: String(s.threads),
    };
    const sizes = [...new Set(['256', '384', '512', '768', '1024', startSize])]
      .sort((a, b) => parseInt(a, 10) - parseInt(b, 10));
    fillSelect('size', sizes);
    const threads = ['0'];
    for (let t = 1; t <= info.cores; ++t) threads.push(String(t));
    if (!threads.includes(start.threads)) start.threads = '0';
    fillSelect('threads', threads, threads.map((t) => (t === '0' ? 'all ' + info.cores + ' cores' : t)));
    const slider = $('iso-slider');
    slider.min = info.min;
    slider.max = info.max;
    slider.step = info.integer_samples && info.max - info.min >= 100 ? 1 : (info.max - info.min) / 1000 || 'any';
    $('value-min').textContent = number(info.min);
    $('value-max').textContent = number(info.max);
    drawHistogram();
    Object.assign(state, start);
    setControls();

    slider.addEventListener('input', () => setIso(Number(slider.value), 'slider'));
    $('iso-number').addEventListener('change', (e) => setIso(Number(e.target.value), 'number'));
    for (const id of ['filter', 'roots', 'camera', 'size', 'threads']) {
      $(id).addEventListener('change', (e) => { state[id] = e.target.value; changed(); });
    }
    $('reset').addEventListener('click', reset);
    $('copy').addEventListener('click', copyCommand);

    const stage = $('stage');
    stage.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      stage.setPointerCapture(e.pointerId);
      stage.classList.add('dragging');
      drag = { x: e.clientX, y: e.clientY, azimuth: state.azimuth, elevation: state.elevation };
    });
    stage.addEventListener('pointermove', (e) => {
      if (!drag) return;
      state.azimuth = drag.azimuth - (e.clientX - drag.x) * DEGREES_PER_PIXEL;
      state.elevation = Math.max(-89, Math.min(89, drag.elevation + (e.clientY - drag.y) * DEGREES_PER_PIXEL));
      changed();
    });
    const endDrag = () => {
      if (!drag) return;
      drag = null;
      stage.classList.remove('dragging');
      changed();
    };
    stage.addEventListener('pointerup', endDrag);
    stage.addEventListener('pointercancel', endDrag);
    stage.addEventListener('wheel', (e) => {
      e.preventDefault();
      state.zoom = Math.max(0.05, Math.min(64, state.zoom * Math.exp(-e.deltaY * 0.0015)));
      changed();
    }, { passive: false });
    stage.addEventListener('keydown', (e) => {
      const turns = { ArrowLeft: [5, 0], ArrowRight: [-5, 0], ArrowUp: [0, -5], ArrowDown: [0, 5] };
      if (turns[e.key]) {
        state.azimuth += turns[e.key][0];
        state.elevation = Math.max(-89, Math.min(89, state.elevation + turns[e.key][1]));
      } else if (e.key === '+' || e.key === '=') {
        state.zoom = Math.min(64, state.zoom * 1.1);
      } else if (e.key === '-') {
        state.zoom = Math.max(0.05, state.zoom / 1.1);
      } else {
        return;
      }
      e.preventDefault();
      changed();
    });
    changed();
  }

  async function copyCommand() {
    const text = $('command').textContent;
    if (!text) return;
    try {
      await navigator.clipboard.writeText(text);
    } catch {
      const range = document.createRange();  // no clipboard access: select it for Ctrl-C
      range.selectNodeContents($('command'));
      getSelection().removeAllRanges();
      getSelection().addRange(range);
      document.execCommand('copy');
    }
    $('copy').textContent = 'Copied';
    setTimeout(() => { $('copy').textContent = 'Copy command'; }, 1200);
  }

  init().catch((e) => showError('could not load the volume description: ' + e.message));
})();
