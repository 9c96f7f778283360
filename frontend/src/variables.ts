/** Variables in scope of the selected instance (its own, its enclosing machines', globals)
 * with live values, sparklines of numeric ones, and click-to-edit (a Python literal). */
import type { InstanceView } from "./protocol";

const HISTORY = 80;

export interface VariablesHooks {
  /** Sends the literal; calls back with an error message, or null when accepted. */
  set(scope: string, name: string, literal: string, done: (error: string | null) => void): void;
}

export function show(value: unknown): string {
  if (typeof value === "string") return JSON.stringify(value);
  if (value === null) return "None";
  if (value === true) return "True";
  if (value === false) return "False";
  if (typeof value === "number") return Number.isInteger(value) ? String(value) : String(+value.toPrecision(6));
  return JSON.stringify(value, (_k, v) => (v === null ? "None" : v === true ? "True" : v === false ? "False" : v));
}

export class VariablesPane {
  /** scope -> name -> value */
  readonly values = new Map<string, Map<string, unknown>>();
  private history = new Map<string, number[]>();
  private rows = new Map<string, { value: HTMLElement; spark: SVGPolylineElement; row: HTMLElement }>();
  private key = "";
  private editing: string | null = null;

  constructor(private readonly host: HTMLElement, private readonly hooks: VariablesHooks) {}

  reset(): void {
    this.values.clear();
    this.history.clear();
  }

  private lastTime = NaN;

  /** Applies a `state` message's changes; `time` is its interpreter time (history advances
   * only when it moves). */
  apply(changes: Record<string, Record<string, unknown>>, full: boolean, time: number): void {
    if (full) this.values.clear();
    for (const [scope, vars] of Object.entries(changes)) {
      let m = this.values.get(scope);
      if (!m) this.values.set(scope, (m = new Map()));
      for (const [k, v] of Object.entries(vars)) m.set(k, v);
    }
    // one history point per state message, for every numeric value (so the line moves in time)
    if (time === this.lastTime) return;
    this.lastTime = time;
    for (const [scope, vars] of this.values) {
      for (const [name, v] of vars) {
        if (typeof v !== "number") continue;
        const id = `${scope}\u0000${name}`;
        const h = this.history.get(id) ?? [];
        h.push(v);
        if (h.length > HISTORY) h.shift();
        this.history.set(id, h);
      }
    }
  }

  dropScopesExcept(live: Set<string>): void {
    for (const scope of [...this.values.keys()]) if (scope !== "" && !live.has(scope)) this.values.delete(scope);
  }

  /** A value as seen from an instance: own scope first, then enclosing instances, then globals. */
  lookup(selected: string | null, instances: InstanceView[], name: string): unknown {
    for (const scope of this.scopes(selected, instances)) {
      const v = this.values.get(scope)?.get(name);
      if (v !== undefined) return v;
    }
    return undefined;
  }

  scopes(selected: string | null, instances: InstanceView[]): string[] {
    const out: string[] = [];
    const byPath = new Map(instances.map((i) => [i.path, i]));
    for (let p: string | null = selected; p; p = byPath.get(p)?.parent ?? null) {
      out.push(p);
      if (!byPath.has(p)) break;
    }
    out.push("");
    return out;
  }

  render(selected: string | null, instances: InstanceView[]): void {
    const scopes = this.scopes(selected, instances);
    const layout = scopes.map((s) => [s, [...(this.values.get(s)?.keys() ?? [])].sort()] as const);
    const key = JSON.stringify(layout);
    if (key !== this.key && this.editing === null) {
      this.key = key;
      this.build(layout);
    }
    const seen = new Set<string>();
    for (const [scope, names] of layout) {
      for (const name of names) {
        const id = `${scope}\u0000${name}`;
        const r = this.rows.get(id);
        if (!r) continue;
        const v = this.values.get(scope)?.get(name);
        if (this.editing !== id) {
          const text = show(v);
          if (r.value.textContent !== text) r.value.textContent = text;
        }
        r.row.classList.toggle("shadowed", seen.has(name));
        seen.add(name);
        const h = this.history.get(id);
        const points = h && h.length > 1 ? sparkPoints(h) : "";
        if (r.spark.getAttribute("points") !== points) r.spark.setAttribute("points", points);
      }
    }
  }

  private build(layout: (readonly [string, string[]])[]): void {
    this.rows.clear();
    const table = document.createElement("table");
    table.className = "lrp-vars";
    for (const [scope, names] of layout) {
      if (!names.length) continue;
      const head = table.insertRow();
      head.className = "lrp-vars-scope";
      const th = document.createElement("th");
      th.colSpan = 3;
      th.textContent = scope === "" ? "globals" : scope;
      head.appendChild(th);
      for (const name of names) {
        const row = table.insertRow();
        row.setAttribute("data-lrp-var", name);
        row.setAttribute("data-lrp-scope", scope);
        const n = row.insertCell();
        n.className = "lrp-var-name";
        n.textContent = name;
        const cell = row.insertCell();
        cell.className = "lrp-var-cell";
        const value = document.createElement("span");
        value.className = "lrp-var-value";
        value.setAttribute("data-lrp-value", "");
        value.title = "click to set a new value (a Python literal)";
        cell.appendChild(value);
        const sc = row.insertCell();
        sc.className = "lrp-var-spark";
        const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
        svg.setAttribute("viewBox", "0 0 80 18");
        svg.setAttribute("preserveAspectRatio", "none");
        const line = document.createElementNS("http://www.w3.org/2000/svg", "polyline");
        svg.appendChild(line);
        sc.appendChild(svg);
        const id = `${scope}\u0000${name}`;
        value.addEventListener("click", () => this.edit(id, scope, name, cell, value));
        this.rows.set(id, { value, spark: line, row });
      }
    }
    this.host.replaceChildren(table);
    if (!layout.some(([, names]) => names.length)) {
      const p = document.createElement("p");
      p.className = "lrp-empty";
      p.textContent = "no variables in scope";
      this.host.appendChild(p);
    }
  }

  private edit(id: string, scope: string, name: string, cell: HTMLElement, value: HTMLElement): void {
    if (this.editing === id) return;
    this.editing = id;
    const input = document.createElement("input");
    input.className = "lrp-var-input";
    input.value = value.textContent ?? "";
    input.spellcheck = false;
    const error = document.createElement("div");
    error.className = "lrp-var-error";
    value.hidden = true;
    cell.append(input, error);
    input.focus();
    input.select();
    const close = () => {
      this.editing = null;
      input.remove();
      error.remove();
      value.hidden = false;
      this.key = ""; // rebuild if the layout changed meanwhile
    };
    input.addEventListener("keydown", (ev) => {
      if (ev.key === "Escape") close();
      if (ev.key !== "Enter") return;
      ev.preventDefault();
      input.disabled = true;
      this.hooks.set(scope, name, input.value, (message) => {
        input.disabled = false;
        if (message === null) {
          value.textContent = input.value;
          close();
        } else {
          error.textContent = message;
          input.focus();
        }
      });
    });
    input.addEventListener("blur", () => {
      if (!input.disabled && !error.textContent) setTimeout(() => { if (this.editing === id && document.activeElement !== input) close(); }, 150);
    });
  }
}

function sparkPoints(h: number[]): string {
  let lo = Math.min(...h), hi = Math.max(...h);
  if (hi === lo) { hi += 1; lo -= 1; }
  return h.map((v, i) => `${((i / (HISTORY - 1)) * 80).toFixed(1)},${(16 - ((v - lo) / (hi - lo)) * 14).toFixed(1)}`).join(" ");
}
