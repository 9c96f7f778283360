/** The page's one WebSocket to the server: numbered messages out (`seq`), JSON in, reconnects. */
import type { ServerMsg } from "./protocol";

export type Listener = (msg: ServerMsg) => void;

export class Connection {
  private ws: WebSocket | null = null;
  private seq = 0;
  private retry = 250;
  private pending = new Map<number, (reply: ServerMsg) => void>();

  constructor(
    private readonly onMessage: Listener,
    private readonly onStatus: (open: boolean) => void,
  ) {}

  connect(): void {
    const proto = location.protocol === "https:" ? "wss:" : "ws:";
    const token = new URLSearchParams(location.search).get("token");
    const url = `${proto}//${location.host}/ws` + (token ? `?token=${encodeURIComponent(token)}` : "");
    const ws = new WebSocket(url);
    this.ws = ws;
    ws.onopen = () => {
      this.seq = 0; // numbering starts again on every connection
      this.retry = 250;
      this.onStatus(true);
    };
    ws.onmessage = (event) => {
      if (this.ws !== ws) return; // a connection dropped (`reconnect`) and still closing
      let msg: ServerMsg;
      try {
        msg = JSON.parse(event.data as string) as ServerMsg;
      } catch {
        return;
      }
      const reply = (msg as { in_reply_to?: number | null }).in_reply_to;
      if (typeof reply === "number" && this.pending.has(reply)) {
        const resolve = this.pending.get(reply)!;
        this.pending.delete(reply);
        resolve(msg);
      }
      this.onMessage(msg);
    };
    ws.onclose = () => this.dropped(ws);
  }

  /** `ws` is gone: say so, and connect again after a while (longer each time). */
  private dropped(ws: WebSocket): void {
    if (this.ws !== ws) return;
    this.ws = null;
    this.onStatus(false);
    this.pending.clear();
    setTimeout(() => this.connect(), this.retry);
    this.retry = Math.min(this.retry * 2, 4000);
  }

  /** Drop this connection and make a new one (which starts with a new `hello`). */
  reconnect(): void {
    const ws = this.ws;
    if (!ws) return;
    this.dropped(ws); // nothing more is read from it while it closes
    ws.close();
  }

  get open(): boolean {
    return this.ws !== null && this.ws.readyState === WebSocket.OPEN;
  }

  /** Sends a message; returns its seq (0 when not connected). */
  send(msg: Record<string, unknown>, onReply?: (reply: ServerMsg) => void): number {
    if (!this.open) return 0;
    const seq = ++this.seq;
    if (onReply) this.pending.set(seq, onReply);
    this.ws!.send(JSON.stringify({ ...msg, seq }));
    return seq;
  }
}
