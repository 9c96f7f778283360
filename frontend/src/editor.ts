/** The program editor: CodeMirror 6 with LRP + Python highlighting, bracket matching, syntax
 * errors from the server's `check` replies underlined, runtime notifications as gutter markers.
 * Every change is sent (first at once, then at most every EDIT_DEBOUNCE_MS); the server applies
 * it to the running interpreter when it parses. */
import { EditorState, StateEffect, StateField, RangeSet, Annotation, Transaction, type Text } from "@codemirror/state";
import {
  EditorView, keymap, lineNumbers, highlightActiveLine, highlightActiveLineGutter,
  gutter, GutterMarker, highlightSpecialChars,
} from "@codemirror/view";
import { defaultKeymap, history, historyKeymap, indentWithTab } from "@codemirror/commands";
import { bracketMatching, indentOnInput } from "@codemirror/language";
import { forEachDiagnostic, setDiagnostics, type Diagnostic as CmDiagnostic } from "@codemirror/lint";
import { searchKeymap, highlightSelectionMatches } from "@codemirror/search";
import { lrp } from "./lrp-lang";
import type { Diagnostic, Notification } from "./protocol";

export const EDIT_DEBOUNCE_MS = 40;

/** Marks transactions that come from the server (another page, the disk), not the user. */
const remote = Annotation.define<boolean>();

class NoticeMarker extends GutterMarker {
  constructor(readonly severity: string, readonly title: string) { super(); }
  eq(other: NoticeMarker): boolean { return other.severity === this.severity && other.title === this.title; }
  toDOM(): Node {
    const el = document.createElement("span");
    el.className = `lrp-notice-marker lrp-sev-${this.severity}`;
    el.textContent = this.severity === "error" ? "●" : "▲";
    el.title = this.title;
    return el;
  }
}

const setNotices = StateEffect.define<{ line: number; severity: string; title: string }[]>();

const noticeField = StateField.define<RangeSet<GutterMarker>>({
  create: () => RangeSet.empty,
  update(value, tr) {
    value = value.map(tr.changes);
    for (const effect of tr.effects) {
      if (effect.is(setNotices)) {
        const doc = tr.state.doc;
        const ranges = effect.value
          .filter((n) => n.line >= 1 && n.line <= doc.lines)
          .map((n) => new NoticeMarker(n.severity, n.title).range(doc.line(n.line).from))
          .sort((a, b) => a.from - b.from);
        value = RangeSet.of(ranges, true);
      }
    }
    return value;
  },
});

/** Whether `state` shows exactly `wanted` (ranges, severities and messages). */
function sameDiagnostics(state: EditorState, wanted: CmDiagnostic[]): boolean {
  const shown: string[] = [];
  forEachDiagnostic(state, (d, from, to) => { shown.push(`${from} ${to} ${d.severity} ${d.message}`); });
  if (shown.length !== wanted.length) return false;
  const want = wanted.map((d) => `${d.from} ${d.to} ${d.severity} ${d.message}`);
  shown.sort();
  want.sort();
  return shown.every((x, i) => x === want[i]);
}

export interface EditorHooks {
  /** Called with the whole text after the user changed it (debounced). */
  onEdit(text: string): void;
}

export class ProgramEditor {
  readonly view: EditorView;
  private timer: number | null = null;
  private lastSent = 0;
  /** The newest text the user made, to be sent. */
  private unsent: Text = EditorState.create().doc;
  /** The gutter's notice markers by line, each with the order it arrived in (`seq`). */
  private notices = new Map<number, { severity: string; title: string; seq: number }>();
  private noticeSeq = 0;
  private diagnosticsShown = false;
  /** How many times diagnostics were handed to CodeMirror (for tests). */
  diagnosticsSet = 0;

  constructor(pane: HTMLElement, private readonly hooks: EditorHooks) {
    // The editor in a box that is not a flex item (absolutely positioned in its pane), of a
    // fixed size and contained: what a keystroke changes in the editor is laid out from
    // that box down. The pane is a flex item, never laid out on its own, so the layout that
    // a keystroke forces (CodeMirror setting the page's selection) walked the whole page
    // from the document down (4,400 layout objects with a 300-state diagram, ~2 ms).
    const parent = document.createElement("div");
    parent.className = "lrp-editor-box";
    Object.assign(parent.style, { position: "absolute", left: "0", top: "0", right: "0", bottom: "0", contain: "strict" });
    pane.appendChild(parent);
    this.view = new EditorView({
      parent,
      state: EditorState.create({
        doc: "",
        extensions: [
          lineNumbers(),
          highlightActiveLineGutter(),
          gutter({ class: "lrp-notice-gutter", markers: (v) => v.state.field(noticeField) }),
          noticeField,
          highlightSpecialChars(),
          history(),
          // The browser's own caret and selection, not CodeMirror's drawSelection(): its
          // cursor layer was measured, redrawn and restyled at every keystroke and blinked
          // by an animation of its own (about 3 ms of the page's main thread per key, 300
          // states, in a trace; the `program` of the key before waits for that thread).
          indentOnInput(),
          bracketMatching(),
          highlightActiveLine(),
          highlightSelectionMatches(),
          keymap.of([...defaultKeymap, ...historyKeymap, ...searchKeymap, indentWithTab]),
          lrp(),
          // Sent from the transaction itself, before CodeMirror re-parses and re-draws (up
          // to 20 ms of highlighting work on a keystroke): the edit is on its way meanwhile.
          EditorState.transactionExtender.of((tr) => {
            if (tr.docChanged && !tr.annotation(remote)) this.schedule(tr.newDoc);
            return null;
          }),
          EditorView.theme({
            "&": { height: "100%", fontSize: "13px" },
            ".cm-scroller": { fontFamily: "ui-monospace, 'DejaVu Sans Mono', monospace" },
          }),
        ],
      }),
    });
  }

  get text(): string {
    return this.view.state.doc.toString();
  }

  /** First change goes out at once (synchronously); changes that follow within the window
   * are coalesced and sent when it ends. */
  private schedule(doc: Text): void {
    this.unsent = doc;
    if (this.timer !== null) return;
    const fire = () => {
      this.timer = null;
      this.lastSent = performance.now();
      this.hooks.onEdit(this.unsent.toString());
    };
    const wait = this.lastSent + EDIT_DEBOUNCE_MS - performance.now();
    if (wait <= 0) fire();
    else this.timer = window.setTimeout(fire, wait);
  }

  /** True while a change of the user has not been sent yet. */
  get pending(): boolean {
    return this.timer !== null;
  }

  /** Replace the text with the server's (another page or the disk); keeps the cursor line. */
  setText(text: string): void {
    if (text === this.text) return;
    const head = Math.min(this.view.state.selection.main.head, text.length);
    this.view.dispatch({
      changes: { from: 0, to: this.view.state.doc.length, insert: text },
      selection: { anchor: head },
      annotations: [remote.of(true), Transaction.addToHistory.of(false)],
    });
  }

  showDiagnostics(diagnostics: Diagnostic[]): void {
    // none shown and none to show: no transaction (CodeMirror would update the view for it)
    if (!diagnostics.length && !this.diagnosticsShown) return;
    const doc = this.view.state.doc;
    const at = (line: number, column: number) => {
      const l = doc.line(Math.max(1, Math.min(line, doc.lines)));
      return Math.min(l.from + Math.max(0, column - 1), l.to);
    };
    const cm: CmDiagnostic[] = diagnostics.map((d) => {
      const from = at(d.line, d.column);
      let to = d.end_line != null && d.end_column != null ? at(d.end_line, d.end_column) : from;
      if (to <= from) to = Math.min(from + 1, doc.length);
      let start = from;
      if (start === to && start > 0) start = to - 1; // at the very end: mark the last character
      return { from: start, to, severity: d.severity, message: d.message, source: "lrp" };
    });
    // The same as CodeMirror shows now (kept in place through the edits since): no
    // transaction, whose view update re-draws the marked lines and sets the page's
    // selection again (a layout) after each keystroke whose check changed nothing.
    if (sameDiagnostics(this.view.state, cm)) return;
    this.diagnosticsShown = cm.length > 0;
    this.diagnosticsSet++;
    this.view.dispatch(setDiagnostics(this.view.state, cm));
  }

  /** Gutter markers for runtime notifications (the newest per line). */
  addNotices(items: Notification[]): void {
    for (const n of items) {
      if (n.line == null || n.severity === "info") continue;
      this.notices.delete(n.line); // the newest last, so a clear keeps what came after it
      this.notices.set(n.line, { severity: n.severity, title: n.message, seq: ++this.noticeSeq });
    }
    this.flushNotices();
  }

  /** How many notices have arrived so far: a mark for `clearNotices`. */
  noticeMark(): number {
    return this.noticeSeq;
  }

  /** Drop the markers of the notices that arrived before `mark` (all of them by default). */
  clearNotices(mark = Infinity): void {
    let dropped = false;
    for (const [line, n] of this.notices) {
      if (n.seq > mark) continue;
      this.notices.delete(line);
      dropped = true;
    }
    if (dropped) this.flushNotices();
  }

  private flushNotices(): void {
    const list = [...this.notices].map(([line, n]) => ({ line, severity: n.severity, title: n.title }));
    this.view.dispatch({ effects: setNotices.of(list) });
  }

  goTo(line: number, column = 1): void {
    const doc = this.view.state.doc;
    const l = doc.line(Math.max(1, Math.min(line, doc.lines)));
    const pos = Math.min(l.from + Math.max(0, column - 1), l.to);
    this.view.dispatch({ selection: { anchor: pos }, effects: EditorView.scrollIntoView(pos, { y: "center" }) });
    this.view.focus();
  }
}
