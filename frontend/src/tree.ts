/** The machine tree: live instances, nested under the states that spawned them; the active
 * states shown; the selected instance highlighted; a click selects. */
import type { InstanceView } from "./protocol";

export class MachineTree {
  private key = "";
  private stateSpans = new Map<string, HTMLElement>();

  constructor(private readonly host: HTMLElement, private readonly onSelect: (path: string) => void) {}

  render(instances: InstanceView[], selected: string | null): void {
    // the rows are rebuilt only when the set of instances or the selection changes; active
    // states are updated in place (so a row stays put under the pointer)
    const key = JSON.stringify([selected, instances.map((i) => [i.path, i.parent])]);
    if (key === this.key) {
      for (const i of instances) {
        const span = this.stateSpans.get(i.path);
        if (span && span.textContent !== i.state) span.textContent = i.state;
      }
      return;
    }
    this.key = key;
    this.stateSpans.clear();
    const byParent = new Map<string | null, InstanceView[]>();
    for (const i of instances) {
      const list = byParent.get(i.parent) ?? [];
      list.push(i);
      byParent.set(i.parent, list);
    }
    const selectedChain = new Set<string>();
    for (let p: string | null = selected; p; p = instances.find((i) => i.path === p)?.parent ?? null) selectedChain.add(p);
    const ul = document.createElement("ul");
    ul.className = "lrp-tree-root";
    const add = (parent: string | null, into: HTMLUListElement) => {
      for (const inst of byParent.get(parent) ?? []) {
        const li = document.createElement("li");
        const row = document.createElement("div");
        row.className = "lrp-tree-row" + (inst.path === selected ? " selected" : "") + (selectedChain.has(inst.path) ? " on-path" : "");
        row.setAttribute("data-lrp-instance", inst.path);
        row.setAttribute("role", "treeitem");
        const segs = inst.path.split("/");
        const via = segs.length >= 3 ? segs[segs.length - 2] : null;
        row.innerHTML = "";
        if (via) {
          const v = document.createElement("span");
          v.className = "lrp-tree-via";
          v.textContent = `${via} ▸ `;
          row.appendChild(v);
        }
        const name = document.createElement("span");
        name.className = "lrp-tree-name";
        name.textContent = segs[segs.length - 1];
        const state = document.createElement("span");
        state.className = "lrp-tree-state";
        state.textContent = inst.state;
        state.title = `active state of ${inst.path}`;
        row.append(name, state);
        this.stateSpans.set(inst.path, state);
        row.addEventListener("click", () => this.onSelect(inst.path));
        li.appendChild(row);
        if (byParent.has(inst.path)) {
          const sub = document.createElement("ul");
          add(inst.path, sub);
          li.appendChild(sub);
        }
        into.appendChild(li);
      }
    };
    add(null, ul);
    this.host.replaceChildren(ul);
    if (!instances.length) {
      const p = document.createElement("p");
      p.className = "lrp-empty";
      p.textContent = "no machine is running";
      this.host.appendChild(p);
    }
  }
}
