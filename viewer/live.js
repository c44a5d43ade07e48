// Live mode, under `radiosity serve`: a control per light (switch, colour, intensity) and per
// material (reflectance). Each change goes to POST /live/relight, whose answer is a stream of
// JSON lines: the solve's progress, then the new radiance per vertex, or word that the hierarchy
// split and the mesh is to be loaded again.

// The server's scene ({materials: [...]}), or null where the page is not served live.
export async function connectLive() {
  try {
    const response = await fetch('/live/scene', { cache: 'no-store' });
    return response.ok ? await response.json() : null;
  } catch {
    return null;
  }
}

// The colour inputs show sRGB; the server takes linear reflectance and emission.
const toLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const toSrgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);

function hexOf(rgb) {
  return '#' + rgb.map((c) => Math.round(255 * Math.min(1, Math.max(0, toSrgb(c)))).toString(16).padStart(2, '0')).join('');
}

function rgbOf(hex) {
  return [1, 3, 5].map((i) => toLinear(parseInt(hex.slice(i, i + 2), 16) / 255));
}

function input(type, attributes, title) {
  const element = document.createElement('input');
  element.type = type;
  Object.assign(element, attributes);
  element.title = title;
  return element;
}

// One row of controls for `material`; `change(fields)` sends what the user changed.
function materialRow(material, change) {
  const row = document.createElement('div');
  row.className = 'live-material';
  row.dataset.material = material.name;
  const name = document.createElement('span');
  name.textContent = material.name;
  row.append(name);
  if (material.light) {
    const on = input('checkbox', { checked: material.on }, 'light on or off');
    on.addEventListener('change', () => change({ on: on.checked }));
    const colour = input('color', { value: hexOf(material.colour) }, 'light colour');
    colour.addEventListener('change', () => change({ colour: rgbOf(colour.value) }));
    const intensity = input('number', { value: material.intensity, min: 0, step: 'any' },
      'intensity: the emission of the largest channel');
    intensity.className = 'live-intensity';
    intensity.addEventListener('change', () => {
      const value = Number(intensity.value);
      if (Number.isFinite(value) && value >= 0) change({ intensity: value });
    });
    row.append(on, colour, intensity);
  }
  const reflectance = input('color', { value: hexOf(material.reflectance) }, 'reflectance');
  reflectance.addEventListener('change', () => change({ reflectance: rgbOf(reflectance.value) }));
  row.append(reflectance);
  return row;
}

// The update's radiance: little-endian float32s in base64 (every browser's host is little-endian).
function floats(base64) {
  const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
  return new Float32Array(bytes.buffer);
}

// Reads the stream of JSON lines of a relight, calling `line` for each.
async function readLines(response, line) {
  const reader = response.body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buffer += value;
    for (let end = buffer.indexOf('\n'); end >= 0; end = buffer.indexOf('\n')) {
      line(JSON.parse(buffer.slice(0, end)));
      buffer = buffer.slice(end + 1);
    }
  }
}

// Builds the controls into `container` for the server's `scene`. `status` shows progress;
// `setRadiance(Float32Array)` takes the new radiance of the vertices (false where they are not
// the loaded mesh's), `reloadModel()` loads the mesh again where it changed.
export function startLive(scene, { container, status, setRadiance, reloadModel }) {
  // One solve at a time: changes made meanwhile wait, merged, for the next request.
  let running = false;
  let waiting = new Map();

  async function relight() {
    running = true;
    const changes = [...waiting].map(([material, fields]) => ({ material, ...fields }));
    waiting = new Map();
    try {
      const response = await fetch('/live/relight', {
        method: 'POST',
        headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ changes }),
      });
      if (!response.ok) {
        status.textContent = `refused: ${(await response.json()).error}`;
      } else {
        await readLines(response, (line) => {
          if (line.type === 'progress') {
            status.textContent = `solving: iteration ${line.iteration}, residual ${line.residual.toExponential(2)}`;
          } else if (line.type === 'error') {
            status.textContent = `solve failed: ${line.message}`;
          } else if (line.type === 'done') {
            status.textContent = `${line.leaves} leaves, ${line.iterations} iterations, ` +
              `${(1e3 * line.solve_s).toFixed(0)} ms${line.converged ? '' : ', NOT converged'}`;
            if (!(line.radiance && setRadiance(floats(line.radiance)))) reloadModel();
            document.body.dataset.liveUpdates = Number(document.body.dataset.liveUpdates ?? 0) + 1;
          }
        });
      }
    } catch (error) {
      status.textContent = `relight failed: ${error.message ?? error}`;
    }
    running = false;
    if (waiting.size > 0) relight();
  }

  const change = (material) => (fields) => {
    waiting.set(material.index, { ...waiting.get(material.index), ...fields });
    if (!running) relight();
  };
  for (const material of scene.materials) container.append(materialRow(material, change(material)));
  document.body.dataset.live = 'ready';
}
