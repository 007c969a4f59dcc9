// The demo page's readouts: the element's stats as a list, and the v(r) plot of its speed field.

const pct = (x) => `${Math.round(100 * x)} %`;

/** The element `el`'s stats in the <dl> `list`, its following in the checkbox `follow`. */
export function showStats(el, list, follow) {
  const s = el.stats;
  if (!s) return;
  window.blastfield.stats = s;
  const rows = [
    ['fps', s.fps.toFixed(0)], ['sim / step', s.solver === 'gpu' ? 'in compute shaders' : `${s.stepMs.toFixed(2)} ms`], ['frame (CPU)', `${s.frameMs.toFixed(2)} ms`],
    ['fragments', `${s.moving} moving · ${s.resting} resting · ${s.fragments} total`],
    ['look', `${pct(s.airborne)} airborne · ${pct(s.resting / Math.max(s.fragments, 1))} resting · ${pct(s.stable)} of those stable`],
    ['triangles', s.triangles.toLocaleString()],
    ['grid', `${s.grid}³`], ['time', `${s.time.toFixed(3)} s (model ${s.diagonal.toPrecision(3)} m, time scale ${s.modelTimeScale.toPrecision(3)})`], ['last cut', `${s.cutMs.toFixed(0)} ms`], ['backend', `${s.backend}`], ['solver', s.solver === 'gpu' ? 'GPU (compute shaders)' : 'CPU'],
  ];
  showRows(list, rows);
  follow.checked = s.following;
}

/** `rows` ([name, value]) in <dl> `list`, its nodes made once and a text set only when it
 *  changed: rebuilding the list re-shaped all its text (10 ms tasks on a slow machine). */
function showRows(list, rows) {
  const make = (tag, text) => Object.assign(document.createElement(tag), { textContent: text });
  if (list.children.length !== 2 * rows.length) list.replaceChildren(...rows.flatMap(([k]) => [make('dt', k), make('dd', '')]));
  rows.forEach(([, v], i) => { const dd = list.children[2 * i + 1]; if (dd.textContent !== v) dd.textContent = v; });
}

/** Whether `drawn` (what a canvas shows) is profile `p` on a canvas of the same size. */
const sameProfile = (drawn, p, c) => drawn && drawn.extent === p.extent && drawn.size === `${c.width}x${c.height}`
  && drawn.speeds.length === p.speeds.length && drawn.speeds.every((s, i) => s === p.speeds[i]);

/** Draws the speed profile v(r) on canvas `c`, unless it shows this profile already. */
export function drawProfile(el, c) {
  const profile = el.speedProfile(96);
  if (!profile || sameProfile(c.drawn, profile, c)) return;
  c.drawn = { speeds: Float32Array.from(profile.speeds), extent: profile.extent, size: `${c.width}x${c.height}` };
  // A software canvas (willReadFrequently): an accelerated one waits, every 100 ms, for the
  // GPU process to finish what it has queued ("GPU backpressure"), which held the page's thread
  // for up to a second while a large model was uploaded or drawn.
  const g = c.getContext('2d', { willReadFrequently: true });
  const v = profile.speeds;
  const max = Math.max(1e-3, ...v);
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = '#555'; g.beginPath(); g.moveTo(0, c.height - 12.5); g.lineTo(c.width, c.height - 12.5); g.stroke();
  g.strokeStyle = '#ff9d42'; g.lineWidth = 1.5; g.beginPath();
  v.forEach((s, i) => {
    const x = (i / (v.length - 1)) * c.width;
    const y = c.height - 12 - (s / max) * (c.height - 24);
    if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
  });
  g.stroke();
  g.fillStyle = '#9aa0a8'; g.font = '10px system-ui';
  g.fillText(`v(r) max ${max.toFixed(1)} m/s`, 4, 11);
  g.fillText(`r → ${profile.extent.toFixed(2)} m`, c.width - 64, c.height - 2);
}
