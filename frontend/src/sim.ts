/** The simulator view: world, line, boxes and walls, the robot with its trail and current
 * sensor readings, on a canvas redrawn at most 30 times a second (only when something changed). */
import type { SimFrame, World } from "./protocol";

const FRAME_MS = 1000 / 30;
const MAX_TRAIL = 5000;

export class SimView {
  private canvas: HTMLCanvasElement;
  private readout: HTMLElement;
  private world: World | null = null;
  private frame: SimFrame | null = null;
  private trail: [number, number][] = [];
  private dirty = false;
  private held = false;
  /** A frame is requested (only while there is something to draw: an idle page asks the
   * browser for no frames). */
  private queued = false;
  private lastDraw = 0;
  private background: HTMLCanvasElement | null = null;
  private bgKey = "";
  frames = 0;

  constructor(private readonly host: HTMLElement) {
    this.canvas = document.createElement("canvas");
    this.canvas.className = "lrp-sim-canvas";
    this.readout = document.createElement("div");
    this.readout.className = "lrp-sim-readout";
    host.append(this.canvas, this.readout);
    new ResizeObserver(() => { this.bgKey = ""; this.changed(); }).observe(host);
  }

  /** While set, the view is not redrawn (a keystroke's frames are kept for its diagram). */
  get hold(): boolean {
    return this.held;
  }

  set hold(on: boolean) {
    this.held = on;
    if (!on && this.dirty) this.request();
  }

  private changed(): void {
    this.dirty = true;
    if (!this.held) this.request();
  }

  private request(): void {
    if (this.queued) return;
    this.queued = true;
    requestAnimationFrame(this.loop);
  }

  /** Draws at most every FRAME_MS, from a frame, and asks for frames only while dirty. */
  private loop = (now: number): void => {
    this.queued = false;
    if (!this.dirty || this.held) return; // `hold = false` asks again
    if (now - this.lastDraw < FRAME_MS - 2) return this.request();
    this.lastDraw = now;
    this.dirty = false;
    this.draw();
  };

  setWorld(world: World | null, frame: SimFrame | null): void {
    this.world = world;
    this.trail = frame ? [...frame.trail] : [];
    this.frame = frame;
    this.bgKey = "";
    this.changed();
    this.host.classList.toggle("no-sim", world === null);
  }

  push(frame: SimFrame): void {
    this.frame = frame;
    // for tests: where the robot is (mm, radians)
    this.host.setAttribute("data-lrp-pose", `${frame.pose.x.toFixed(2)},${frame.pose.y.toFixed(2)},${frame.pose.theta.toFixed(4)}`);
    for (const p of frame.trail) this.trail.push(p);
    if (this.trail.length > MAX_TRAIL) this.trail.splice(0, this.trail.length - MAX_TRAIL);
    this.changed();
  }

  private transform(): { s: number; ox: number; oy: number; w: number; h: number } {
    const w = this.host.clientWidth, h = Math.max(40, this.host.clientHeight - this.readout.offsetHeight);
    const [ww, wh] = this.world?.size ?? [1000, 1000];
    const s = Math.min(w / ww, h / wh) * 0.98;
    return { s, ox: (w - ww * s) / 2, oy: (h - wh * s) / 2, w, h };
  }

  private draw(): void {
    const world = this.world;
    const dpr = window.devicePixelRatio || 1;
    const { s, ox, oy, w, h } = this.transform();
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
      this.canvas.style.width = `${w}px`;
      this.canvas.style.height = `${h}px`;
    }
    this.frames++;
    const ctx = this.canvas.getContext("2d");
    if (!ctx || !world) return;
    const [, wh] = world.size;
    const X = (x: number) => ox + x * s;
    const Y = (y: number) => oy + (wh - y) * s; // y grows upwards in the world
    const key = `${w}x${h}@${dpr}`;
    if (key !== this.bgKey || !this.background) {
      this.bgKey = key;
      this.background = this.drawBackground(world, X, Y, s, w, h, dpr);
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.background, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (this.trail.length > 1) {
      ctx.strokeStyle = "rgba(14, 165, 233, 0.9)";
      ctx.lineWidth = 2.5;
      ctx.beginPath();
      ctx.moveTo(X(this.trail[0][0]), Y(this.trail[0][1]));
      for (const [x, y] of this.trail) ctx.lineTo(X(x), Y(y));
      ctx.stroke();
    }
    const f = this.frame;
    if (f) {
      const r = (world.robot?.body_radius ?? 60) * s;
      const cx = X(f.pose.x), cy = Y(f.pose.y);
      const dx = Math.cos(f.pose.theta), dy = -Math.sin(f.pose.theta);
      ctx.fillStyle = f.sensors.bumper ? "rgba(220, 38, 38, 0.85)" : "rgba(249, 115, 22, 0.85)";
      ctx.strokeStyle = "#7c2d12";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(cx, cy, Math.max(4, r), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(cx + dx * Math.max(6, r), cy + dy * Math.max(6, r));
      ctx.strokeStyle = "#111827";
      ctx.lineWidth = 2;
      ctx.stroke();
      const lo = (world.robot?.light_offset ?? 0) * s;
      ctx.fillStyle = f.sensors.light != null && f.sensors.light < 128 ? "#111827" : "#fde047";
      ctx.beginPath();
      ctx.arc(cx + dx * lo, cy + dy * lo, 3, 0, 2 * Math.PI);
      ctx.fill();
      if (f.sensors.range_mm != null && Number.isFinite(f.sensors.range_mm)) {
        const d = f.sensors.range_mm * s;
        ctx.strokeStyle = "rgba(220, 38, 38, 0.45)";
        ctx.setLineDash([4, 4]);
        ctx.beginPath();
        ctx.moveTo(cx + dx * r, cy + dy * r);
        ctx.lineTo(cx + dx * (r + d), cy + dy * (r + d));
        ctx.stroke();
        ctx.setLineDash([]);
      }
      const sen = f.sensors;
      const text = [
        `light ${sen.light ?? "–"}`,
        `bumper ${sen.bumper ? "pressed" : "free"}`,
        `range ${sen.range_mm != null && Number.isFinite(sen.range_mm) ? `${Math.round(sen.range_mm)} mm` : "–"}`,
        `t ${(f.time_ms / 1000).toFixed(1)} s`,
      ].join(" · ");
      if (this.readout.textContent !== text) this.readout.textContent = text;
    }
  }

  private drawBackground(world: World, X: (x: number) => number, Y: (y: number) => number, s: number, w: number, h: number, dpr: number): HTMLCanvasElement {
    const c = document.createElement("canvas");
    c.width = Math.round(w * dpr);
    c.height = Math.round(h * dpr);
    const ctx = c.getContext("2d")!;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const [ww, wh] = world.size;
    const white = world.white ?? 230;
    ctx.fillStyle = `rgb(${white},${white},${white})`;
    ctx.fillRect(X(0), Y(wh), ww * s, wh * s);
    ctx.strokeStyle = "#475569";
    ctx.lineWidth = 2;
    ctx.strokeRect(X(0), Y(wh), ww * s, wh * s);
    const dark = world.dark ?? 20;
    ctx.strokeStyle = `rgb(${dark},${dark},${dark})`;
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    for (const line of world.lines ?? []) {
      if (!line.points.length) continue;
      ctx.lineWidth = Math.max(1, line.width * s);
      ctx.beginPath();
      ctx.moveTo(X(line.points[0][0]), Y(line.points[0][1]));
      for (const [x, y] of line.points) ctx.lineTo(X(x), Y(y));
      if (line.closed) ctx.closePath();
      ctx.stroke();
    }
    ctx.fillStyle = "#94a3b8";
    ctx.strokeStyle = "#334155";
    ctx.lineWidth = 1;
    for (const box of world.boxes ?? []) {
      ctx.save();
      ctx.translate(X(box.center[0]), Y(box.center[1]));
      ctx.rotate(-(box.angle ?? 0));
      ctx.fillRect((-box.size[0] / 2) * s, (-box.size[1] / 2) * s, box.size[0] * s, box.size[1] * s);
      ctx.strokeRect((-box.size[0] / 2) * s, (-box.size[1] / 2) * s, box.size[0] * s, box.size[1] * s);
      ctx.restore();
    }
    ctx.strokeStyle = "#334155";
    for (const wall of world.walls ?? []) {
      if (!wall.points.length) continue;
      ctx.lineWidth = Math.max(1, wall.thickness * s);
      ctx.beginPath();
      ctx.moveTo(X(wall.points[0][0]), Y(wall.points[0][1]));
      for (const [x, y] of wall.points) ctx.lineTo(X(x), Y(y));
      ctx.stroke();
    }
    return c;
  }
}
