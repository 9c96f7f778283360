/** Resizable panes: a `.lrp-split` handle between two panes of a flex container moves the
 * boundary; sizes are kept as flex-grow weights so the page still fits any window. */

export function enableSplitters(root: HTMLElement): void {
  for (const handle of root.querySelectorAll<HTMLElement>(".lrp-split")) {
    const vertical = handle.parentElement!.classList.contains("lrp-col");
    handle.addEventListener("pointerdown", (ev) => {
      const a = handle.previousElementSibling as HTMLElement, b = handle.nextElementSibling as HTMLElement;
      if (!a || !b) return;
      ev.preventDefault();
      handle.setPointerCapture(ev.pointerId);
      const size = (e: HTMLElement) => (vertical ? e.getBoundingClientRect().height : e.getBoundingClientRect().width);
      const sa = size(a), sb = size(b);
      const start = vertical ? ev.clientY : ev.clientX;
      // freeze every sibling pane at its current size as its weight
      for (const c of handle.parentElement!.children) {
        if (c.classList.contains("lrp-split")) continue;
        (c as HTMLElement).style.flex = `${size(c as HTMLElement)} 1 0px`;
      }
      const move = (e: PointerEvent) => {
        const d = (vertical ? e.clientY : e.clientX) - start;
        const min = 60;
        const na = Math.max(min, Math.min(sa + sb - min, sa + d));
        a.style.flex = `${na} 1 0px`;
        b.style.flex = `${sa + sb - na} 1 0px`;
        window.dispatchEvent(new Event("lrp-resize"));
      };
      const up = () => {
        handle.removeEventListener("pointermove", move);
        handle.removeEventListener("pointerup", up);
      };
      handle.addEventListener("pointermove", move);
      handle.addEventListener("pointerup", up);
    });
  }
}
