/** Notifications: toasts that close by themselves, and a scrollable log of everything with
 * file:line:col; clicking an entry moves the editor there. */
import type { Notification } from "./protocol";

export const TOAST_MS = 4000;
const MAX_TOASTS = 4;
const MAX_LOG = 500;
/** The same notification is not toasted again this soon after its toast closed. */
const QUIET_MS = 6000;

export class Notifier {
  private toasts = new Map<string, { el: HTMLElement; timer: number; count: number }>();
  private log: HTMLElement;
  private quiet = new Map<string, number>();
  private scrollQueued = false;

  constructor(private readonly toastHost: HTMLElement, logHost: HTMLElement, private readonly goTo: (line: number, column: number) => void) {
    this.log = document.createElement("ol");
    this.log.className = "lrp-log";
    logHost.appendChild(this.log);
  }

  /** Adds to the log; toasts only the new ones (not the history sent in `hello`). */
  add(items: Notification[], toast: boolean): void {
    for (const n of items) {
      this.logEntry(n);
      if (toast) this.toast(n);
    }
    while (this.log.childElementCount > MAX_LOG) this.log.firstElementChild?.remove();
    this.scrollToEnd();
  }

  /** The log shows its newest entry, once the next frame laid it out: reading its height
   * now would make the browser lay the page out at once, and again in that frame. */
  private scrollToEnd(): void {
    if (this.scrollQueued) return;
    this.scrollQueued = true;
    requestAnimationFrame(() => setTimeout(() => {
      this.scrollQueued = false;
      const box = this.log.parentElement;
      box?.scrollTo({ top: box.scrollHeight });
    }, 0));
  }

  private where(n: Notification, short = false): string {
    const file = short ? (n.file ?? "").split("/").pop() ?? "" : n.file ?? "";
    if (n.line == null) return file;
    return `${file}:${n.line}:${n.column ?? 1}`;
  }

  private logEntry(n: Notification): void {
    const li = document.createElement("li");
    li.className = `lrp-log-entry lrp-sev-${n.severity}`;
    const where = document.createElement("span");
    where.className = "lrp-where";
    where.textContent = this.where(n, true);
    where.title = this.where(n);
    const msg = document.createElement("span");
    msg.className = "lrp-msg";
    msg.textContent = `${n.kind}: ${n.message}`;
    li.append(where, msg);
    if (n.line != null) {
      li.classList.add("clickable");
      li.addEventListener("click", () => this.goTo(n.line!, n.column ?? 1));
    }
    this.log.appendChild(li);
  }

  /** A toast; the same message again while it shows counts up instead of piling up. */
  toast(n: Notification): void {
    // one toast per kind and place: a newer message there replaces the text of the older
    // (typing into a failing block gives a new message per keystroke)
    const key = n.line != null ? `${n.kind}|${n.line}` : `${n.severity}|${n.kind}|${n.message}`;
    const old = this.toasts.get(key);
    if (old) {
      old.count++;
      const c = old.el.querySelector(".lrp-toast-count");
      if (c) c.textContent = `×${old.count}`;
      const body = old.el.querySelector(".lrp-toast-body");
      if (body) body.textContent = n.message;
      return; // the timer is not extended: a toast always closes by itself
    }
    if ((this.quiet.get(key) ?? 0) > performance.now()) return; // just shown: only in the log
    if (this.toasts.size >= MAX_TOASTS) this.close(this.toasts.keys().next().value as string);
    const el = document.createElement("div");
    el.className = `lrp-toast lrp-sev-${n.severity}`;
    el.setAttribute("data-lrp-toast", n.kind);
    el.setAttribute("role", "status");
    const where = this.where(n, true);
    const head = document.createElement("div");
    head.className = "lrp-toast-head";
    head.textContent = `${n.kind}${where ? ` at ${where}` : ""}`;
    const count = document.createElement("span");
    count.className = "lrp-toast-count";
    head.appendChild(count);
    const body = document.createElement("div");
    body.className = "lrp-toast-body";
    body.textContent = n.message;
    el.append(head, body);
    el.addEventListener("click", () => {
      if (n.line != null) this.goTo(n.line, n.column ?? 1);
      this.close(key);
    });
    this.toastHost.appendChild(el);
    this.toasts.set(key, { el, count: 1, timer: window.setTimeout(() => this.close(key), TOAST_MS) });
  }

  private close(key: string): void {
    const t = this.toasts.get(key);
    if (!t) return;
    this.quiet.set(key, performance.now() + QUIET_MS);
    window.clearTimeout(t.timer);
    this.toasts.delete(key);
    t.el.classList.add("leaving");
    window.setTimeout(() => t.el.remove(), 250);
  }
}
