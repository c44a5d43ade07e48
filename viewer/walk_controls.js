// First-person walking: drag to look around, WASD or the arrow keys to walk in the horizontal
// plane, Q and E to go down and up; the speed follows the size of the scene.
import { Euler, Vector3 } from 'three';

export class WalkControls {
  constructor(camera, element, sceneSize) {
    this.camera = camera;
    this.element = element;
    this.speed = 0.4 * sceneSize;  // per second; set again for each model
    this.enabled = false;
    this.keys = new Set();
    this.dragging = false;
    this.onDown = (e) => { if (this.enabled) { this.dragging = true; this.last = [e.clientX, e.clientY]; } };
    this.onUp = () => { this.dragging = false; };
    this.onMove = (e) => this.look(e);
    this.onKeyDown = (e) => { if (this.enabled) this.keys.add(e.code); };
    this.onKeyUp = (e) => this.keys.delete(e.code);
    element.addEventListener('pointerdown', this.onDown);
    window.addEventListener('pointerup', this.onUp);
    window.addEventListener('pointermove', this.onMove);
    window.addEventListener('keydown', this.onKeyDown);
    window.addEventListener('keyup', this.onKeyUp);
  }

  look(e) {
    if (!this.enabled || !this.dragging) return;
    const [x, y] = this.last;
    this.last = [e.clientX, e.clientY];
    const euler = new Euler().setFromQuaternion(this.camera.quaternion, 'YXZ');
    euler.y -= 0.004 * (e.clientX - x);
    // Not quite straight up or down, where yaw would flip.
    euler.x = Math.max(-1.5, Math.min(1.5, euler.x - 0.004 * (e.clientY - y)));
    this.camera.quaternion.setFromEuler(euler);
  }

  update(seconds) {
    if (!this.enabled) return;
    const forward = new Vector3();
    this.camera.getWorldDirection(forward);
    forward.y = 0;
    if (forward.lengthSq() > 0) forward.normalize();
    const right = new Vector3().crossVectors(forward, this.camera.up).normalize();
    const step = new Vector3();
    const held = (...codes) => codes.some((c) => this.keys.has(c));
    if (held('KeyW', 'ArrowUp')) step.add(forward);
    if (held('KeyS', 'ArrowDown')) step.sub(forward);
    if (held('KeyD', 'ArrowRight')) step.add(right);
    if (held('KeyA', 'ArrowLeft')) step.sub(right);
    if (held('KeyE')) step.y += 1;
    if (held('KeyQ')) step.y -= 1;
    if (step.lengthSq() > 0) this.camera.position.addScaledVector(step.normalize(), this.speed * seconds);
  }
}
