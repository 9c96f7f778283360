/** Controls and status: pause/resume/step/restart/interrupt, loop delay, simulation speed, and
 * the status line (running or paused, steps, steps/s, interpreter time, last update). */
import { hitDetail, hitText } from "./breakpoints";
import type { StateMsg, UpdateMsg } from "./protocol";

export interface ControlHooks {
  command(action: string): void;
  delay(ms: number): void;
  speed(factor: number | "max"): void;
}

/** One formatter for every state message (`toLocaleString` builds a new one per call, the
 * dearest part of a status line at 30 messages a second). */
const counts = new Intl.NumberFormat("en-US");

function fmtTime(ms: number): string {
  const s = ms / 1000;
  if (s < 60) return `${s.toFixed(1)} s`;
  const m = Math.floor(s / 60);
  return `${m} min ${(s - m * 60).toFixed(0).padStart(2, "0")} s`;
}

export class Controls {
  private buttons = new Map<string, HTMLButtonElement>();
  private status: HTMLElement;
  /** The status line's box and how many characters wide it was made. */
  private statusBox: HTMLElement;
  private statusChars = 0;
  private update: HTMLElement;
  private stuck: HTMLElement;
  private hit: HTMLElement;
  private delay: HTMLInputElement;
  private delayOut: HTMLElement;
  private speed: HTMLSelectElement;
  private speedBox: HTMLElement;
  private touchingDelay = 0;

  constructor(host: HTMLElement, footer: HTMLElement, private readonly hooks: ControlHooks) {
    const bar = document.createElement("div");
    bar.className = "lrp-buttons";
    const labels: Record<string, string> = { pause: "❚❚ Pause", resume: "▶ Resume", step: "▶❚ Step", restart: "⟲ Restart", interrupt: "■ Interrupt" };
    for (const action of ["pause", "resume", "step", "restart", "interrupt"]) {
      const b = document.createElement("button");
      b.setAttribute("data-lrp-action", action);
      b.textContent = labels[action];
      b.addEventListener("click", () => hooks.command(action));
      bar.appendChild(b);
      this.buttons.set(action, b);
    }
    this.buttons.get("interrupt")!.hidden = true;
    this.buttons.get("interrupt")!.classList.add("danger");

    const delayBox = document.createElement("label");
    delayBox.className = "lrp-delay";
    delayBox.textContent = "delay ";
    this.delay = document.createElement("input");
    this.delay.type = "range";
    this.delay.min = "0";
    this.delay.max = "1000";
    this.delay.step = "10";
    this.delay.value = "0";
    this.delay.title = "loop delay: wall time the run waits after each step";
    this.delayOut = document.createElement("output");
    this.delayOut.textContent = "0 ms";
    this.delay.addEventListener("input", () => {
      this.touchingDelay = performance.now();
      this.delayOut.textContent = `${this.delay.value} ms`;
      hooks.delay(Number(this.delay.value));
    });
    delayBox.append(this.delay, this.delayOut);

    this.speedBox = document.createElement("label");
    this.speedBox.className = "lrp-speed";
    this.speedBox.textContent = "sim speed ";
    this.speed = document.createElement("select");
    for (const f of ["1", "2", "5", "10", "max"]) {
      const o = document.createElement("option");
      o.value = f;
      o.textContent = f === "max" ? "max" : `×${f}`;
      this.speed.appendChild(o);
    }
    this.speed.addEventListener("change", () => hooks.speed(this.speed.value === "max" ? "max" : Number(this.speed.value)));
    this.speedBox.appendChild(this.speed);
    this.speedBox.hidden = true;

    this.statusBox = document.createElement("div");
    this.statusBox.className = "lrp-status-box";
    const fit = document.createElement("div");
    fit.className = "lrp-status-fit";
    this.status = document.createElement("div");
    this.status.className = "lrp-status";
    this.status.setAttribute("data-lrp-status", "");
    fit.appendChild(this.status);
    this.statusBox.appendChild(fit);
    this.setStatus("connecting…");
    this.update = document.createElement("div");
    this.update.className = "lrp-update";
    this.stuck = document.createElement("div");
    this.stuck.className = "lrp-stuck";
    this.stuck.hidden = true;
    this.hit = document.createElement("div");
    this.hit.className = "lrp-hit";
    this.hit.setAttribute("data-lrp-hit", "");
    this.hit.hidden = true;
    host.append(bar, delayBox, this.speedBox, this.statusBox);
    footer.append(this.stuck, this.hit, this.update);
  }

  enableSim(on: boolean): void {
    this.speedBox.hidden = !on;
  }

  /** The status line's text; its box is made as wide as the text (in the box's monospace
   * characters, plus its padding and the running / paused mark) only when the text's length
   * changes, so the 30 Hz new texts of a run are laid out inside the box alone. */
  private setStatus(text: string, paused = false): void {
    this.status.textContent = text;
    const chars = text.length + (paused ? 6 : 5); // "● " or "❚❚ ", and the padding
    if (chars !== this.statusChars) {
      this.statusChars = chars;
      this.statusBox.style.width = `${chars}ch`;
    }
  }

  disconnected(): void {
    this.setStatus("disconnected: reconnecting…");
    this.status.classList.add("offline");
  }

  showState(s: StateMsg, onStuck: (line: number | null) => void): void {
    if (this.status.classList.contains("offline")) this.status.classList.remove("offline");
    const hits = s.paused_at ?? [];
    const head = hits.length ? hitText(hits) : s.status; // "paused at breakpoint ...": still starts with the status
    const rate = hits.length ? "" : ` · ${counts.format(Math.round(s.steps_per_s))} steps/s`;
    const text = `${head} · step ${counts.format(s.step)}${rate} · t = ${fmtTime(s.time_ms)}`;
    if (this.status.textContent !== text) {
      this.setStatus(text, s.status === "paused");
      this.status.title = hits.length ? `${text}\n${hitDetail(hits)}` : text;
      this.status.classList.toggle("at-breakpoint", hits.length > 0);
      this.statusBox.classList.toggle("at-breakpoint", hits.length > 0);
      // each write only when it changes something: at 30 state messages a second, an
      // attribute set to its own value still makes the browser recalculate the style
      if (this.hit.hidden !== (hits.length === 0)) this.hit.hidden = hits.length === 0;
      const detail = hits.length ? hitDetail(hits) : "";
      if (this.hit.textContent !== detail) this.hit.textContent = detail;
    }
    if (this.status.dataset.status !== s.status) this.status.dataset.status = s.status;
    const paused = s.status === "paused";
    const enable = (action: string, on: boolean) => {
      const b = this.buttons.get(action)!;
      if (b.disabled === on) b.disabled = !on;
    };
    enable("pause", s.status === "running");
    enable("resume", paused);
    enable("step", paused);
    enable("restart", s.status !== "stopped");
    if (performance.now() - this.touchingDelay > 1500 && s.delay_ms != null && this.delay.value !== String(s.delay_ms)) {
      this.delay.value = String(s.delay_ms);
      this.delayOut.textContent = `${Math.round(s.delay_ms)} ms`;
    }
    if (s.speed != null && document.activeElement !== this.speed) {
      const v = s.speed === "max" || s.speed === Infinity ? "max" : String(s.speed);
      if (this.speed.value !== v && [...this.speed.options].some((o) => o.value === v)) this.speed.value = v;
    }
    const interrupt = this.buttons.get("interrupt")!;
    if (s.stuck) {
      interrupt.hidden = false;
      this.stuck.hidden = false;
      const where = s.stuck.line != null ? ` (line ${s.stuck.line})` : "";
      this.stuck.textContent = `stuck for ${(s.stuck.for_ms / 1000).toFixed(1)} s in ${s.stuck.where}${where}: Interrupt makes it fail`;
      interrupt.title = `interrupt the block${where}`;
      this.stuck.onclick = () => onStuck(s.stuck?.line ?? null);
    } else if (!interrupt.hidden) {
      interrupt.hidden = true;
      this.stuck.hidden = true;
    }
  }

  showUpdate(u: UpdateMsg): void {
    const parts = [u.summary || (u.restarted ? "restarted" : "continued")];
    if (u.reason && !parts[0].includes(u.reason)) parts.push(u.reason);
    const detail = [
      ...u.added.map((a) => `+${a}`),
      ...u.removed.map((r) => `−${r}`),
      ...u.changed.map((c) => `~${c}`),
    ];
    this.update.textContent = `last update: ${parts.join(" — ")}`;
    this.update.title = detail.join("\n");
    this.update.classList.toggle("restarted", u.restarted);
    this.update.setAttribute("data-lrp-update", !u.applied ? "refused" : u.restarted ? "restarted" : "continued");
  }
}
