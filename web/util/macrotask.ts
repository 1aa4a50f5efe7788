// One turn of the event loop, so that queued messages (a cancel, an abort) and timers run
// between slices of long work, without the browsers' clamp: HTML makes a setTimeout nested
// five deep wait at least 4 ms, so a loop of `await setTimeout(0)` sleeps ~4 ms a turn
// (34 turns in a 3-minute song's analysis: ~0.14 s of a 0.9 s job). A MessageChannel
// message is a task with no clamp; Node has setImmediate.
type Resolve = () => void;

let channel: { port: MessagePort; waiting: Resolve[] } | null = null;

function viaChannel(): Promise<void> {
  if (!channel) {
    const pair = new MessageChannel();
    const waiting: Resolve[] = [];
    pair.port1.onmessage = () => waiting.shift()?.();
    channel = { port: pair.port2, waiting };
  }
  const { port, waiting } = channel;
  return new Promise((resolve) => {
    waiting.push(resolve);
    port.postMessage(null);
  });
}

export function nextMacrotask(): Promise<void> {
  if (typeof setImmediate === 'function') return new Promise((resolve) => setImmediate(resolve));
  if (typeof MessageChannel === 'function') return viaChannel();
  return new Promise((resolve) => setTimeout(resolve, 0));
}
