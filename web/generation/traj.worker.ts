// The trajectory network in a worker of its own: while it runs window k's trajectory, the
// generation worker runs window k + 1's BPS and RPS (edited-dance.ts generateOverlapped),
// so a song's windows take about the time of their poses alone on two cores. Started by
// the generation worker with the trajectory graph it has verified, on the same WASM build
// and session options (onnx.ts openWasmSession): the same root path, bit for bit.
/// <reference lib="webworker" />
import { openWasmSession, preloadWasmRuntime, type ModelSession } from './onnx.ts';
import type { FromTrajectoryWorker, ToTrajectoryWorker } from './protocol.ts';

declare const self: DedicatedWorkerGlobalScope;

// The runtime's script now, when the page is idle: a song's processing must make no request.
const runtime = preloadWasmRuntime();
runtime.catch(() => undefined);

let session: Promise<ModelSession> | null = null;
let dims: readonly number[] = [];
const post = (message: FromTrajectoryWorker, transfer: Transferable[] = []): void => self.postMessage(message, transfer);

self.onmessage = (event: MessageEvent<ToTrajectoryWorker>): void => {
  const message = event.data;
  if (message.type === 'open') {
    dims = message.dims;
    session = runtime.then(() => openWasmSession('traj', message.bytes, message.wasm));
    // Runs first (the first allocates; more let the runtime's code tier up), then ready.
    const runs = Math.max(1, message.warmUpRuns);
    session
      .then(async (s) => {
        const poses = new Float32Array(dims.reduce((a, b) => a * b, 1));
        for (let i = 0; i < runs; i++) await s.run({ poses: { data: poses, dims } });
      })
      .then(() => post({ type: 'ready' }), (error: unknown) => post({ type: 'failed', message: error instanceof Error ? error.message : String(error) }));
    return;
  }
  const { id, poses } = message;
  void (async () => {
    try {
      if (!session) throw new Error('trajectory worker: "run" before "open"');
      const s = await session;
      const t = performance.now();
      const { root_disp: rootDisp } = await s.run({ poses: { data: poses, dims } });
      post({ type: 'result', id, rootDisp, ms: performance.now() - t }, [rootDisp.buffer]);
    } catch (error) {
      post({ type: 'run-failed', id, message: error instanceof Error ? error.message : String(error) });
    }
  })();
};
