// The radiosity viewer: loads a .glb of radiosity --export (file picker or ?model=URL), shows it
// unlit with its vertex colours, and re-exposes them from the linear radiance it carries. Under
// radiosity serve it loads the served solution and adds the live controls (live.js).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { WalkControls } from './walk_controls.js';
import { connectLive, startLive } from './live.js';

const status = document.getElementById('status');
const exposureInput = document.getElementById('exposure');
const exposureValue = document.getElementById('exposure-value');
const wireframeInput = document.getElementById('wireframe');
const modeInput = document.getElementById('mode');

const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 1000);
const orbit = new OrbitControls(camera, renderer.domElement);
const walk = new WalkControls(camera, renderer.domElement, 1);
let model = null;
let exposureScale = 1;  // the export's automatic exposure (asset.extras.exposure_scale)

// COLOR_0 = min(1, scale * 2^stops * _RADIANCE): linear, encoded to sRGB by the renderer as
// the PNG output is.
function applyExposure() {
  const stops = Number(exposureInput.value);
  exposureValue.textContent = (stops >= 0 ? '+' : '') + stops.toFixed(1);
  if (!model) return;
  const scale = exposureScale * Math.pow(2, stops);
  model.traverse((object) => {
    const geometry = object.geometry;
    const radiance = geometry?.getAttribute('_radiance');
    const colour = geometry?.getAttribute('color');
    if (!radiance || !colour) return;
    for (let i = 0; i < radiance.array.length; ++i) {
      colour.array[i * colour.itemSize / radiance.itemSize] = Math.min(1, scale * radiance.array[i]);
    }
    colour.needsUpdate = true;
  });
}

function applyWireframe() {
  model?.traverse((object) => { if (object.material) object.material.wireframe = wireframeInput.checked; });
}

function applyMode() {
  const walking = modeInput.value === 'walk';
  orbit.enabled = !walking;
  walk.enabled = walking;
  if (!walking) {
    // Orbit about the point straight ahead, as far as the model's centre.
    const ahead = new THREE.Vector3();
    camera.getWorldDirection(ahead);
    const centre = new THREE.Box3().setFromObject(model ?? scene).getCenter(new THREE.Vector3());
    orbit.target.copy(camera.position).addScaledVector(ahead, Math.max(1e-6, centre.sub(camera.position).dot(ahead)));
    orbit.update();
  }
}

// From the export's camera where it has one, else from in front of the bounding box.
function placeCamera(gltf) {
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  camera.near = 1e-3 * size;
  camera.far = 100 * size;
  const exported = gltf.cameras[0];
  if (exported) {
    exported.updateWorldMatrix(true, false);
    exported.matrixWorld.decompose(camera.position, camera.quaternion, new THREE.Vector3());
    camera.fov = exported.fov;
  } else {
    const centre = box.getCenter(new THREE.Vector3());
    camera.position.set(centre.x, centre.y, box.max.z + size);
    camera.lookAt(centre);
  }
  camera.updateProjectionMatrix();
  walk.speed = 0.4 * size;
  applyMode();
}

// `keepView`: the same scene again (live mode's new mesh), seen from where the user is.
function show(gltf, name, keepView = false) {
  if (model) scene.remove(model);
  model = gltf.scene;
  scene.add(model);
  exposureScale = gltf.parser.json.asset?.extras?.exposure_scale ?? 1;
  if (!keepView) placeCamera(gltf);
  applyExposure();
  applyWireframe();
  let vertices = 0;
  model.traverse((object) => { vertices += object.geometry?.getAttribute('position')?.count ?? 0; });
  status.textContent = `${name}: ${vertices} vertices`;
  document.body.dataset.loaded = 'true';
}

// Live mode's update: the radiance of every vertex, in the order of the loaded mesh. False where
// it is not that mesh's (another page's solve split the hierarchy since this one loaded it).
function setRadiance(values) {
  let applied = false;
  model?.traverse((object) => {
    const radiance = object.geometry?.getAttribute('_radiance');
    if (!radiance || radiance.array.length !== values.length) return;
    radiance.array.set(values);
    radiance.needsUpdate = true;
    applied = true;
  });
  applyExposure();
  return applied;
}

function fail(name, error) {
  status.textContent = `${name}: cannot load: ${error.message ?? error}`;
  document.body.dataset.loaded = 'error';
}

const loader = new GLTFLoader();
document.getElementById('file').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (!file) return;
  loader.parse(await file.arrayBuffer(), '', (gltf) => show(gltf, file.name), (e) => fail(file.name, e));
});
exposureInput.addEventListener('input', applyExposure);
wireframeInput.addEventListener('change', applyWireframe);
modeInput.addEventListener('change', applyMode);
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

const parameters = new URLSearchParams(window.location.search);
// ?exposure=STOPS and ?wireframe=1 set the controls from the start.
if (parameters.has('exposure')) exposureInput.value = parameters.get('exposure');
wireframeInput.checked = parameters.get('wireframe') === '1';
const live = await connectLive();
const url = parameters.get('model') ?? (live ? '/model.glb' : null);
if (url) loader.load(url, (gltf) => show(gltf, url), undefined, (e) => fail(url, e));
if (live) {
  startLive(live, {
    container: document.getElementById('live'),
    status,
    setRadiance,
    reloadModel: () => loader.load('/model.glb', (gltf) => show(gltf, '/model.glb', true), undefined,
      (e) => fail('/model.glb', e)),
  });
}
// ?panel=0 hides the controls, for screenshots.
if (parameters.get('panel') === '0') document.getElementById('panel').classList.add('hidden');

const timer = new THREE.Timer();
renderer.setAnimationLoop((time) => {
  timer.update(time);
  walk.update(timer.getDelta());
  renderer.render(scene, camera);
});
