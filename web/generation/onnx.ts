// The only module of the project that imports onnxruntime-web, and only once it knows
// which backend will run: for WebGPU the 'onnxruntime-web' bundle (WebGPU (JSEP) and WASM
// in one 28 MB .wasm), for WASM alone 'onnxruntime-web/wasm' (14 MB, and about a third of
// the other's compile time: measured in docs/JOURNEY.md). Under Node 'onnxruntime-web'
// resolves to the package's Node build of the WASM backend.
import type * as Ort from 'onnxruntime-web';
import type { Dim, TensorDtype, TensorSpec } from './spec.ts';
import { ORT_WASM_URLS, type OrtBuild } from './wasm-location.ts';
import { markJourney } from '../util/journey-marks.ts';

export type BackendName = 'webgpu' | 'wasm';
export const BACKEND_NAMES: readonly BackendName[] = Object.freeze(['webgpu', 'wasm']);

/** Which backend runs the networks, and why each one tried before it was not used. */
export interface BackendReport {
  readonly backend: BackendName;
  readonly fallbacks: readonly { readonly backend: BackendName; readonly reason: string }[];
}

/** A tensor handed to or returned by a network: plain CPU data, row-major. */
export interface HostTensor {
  readonly data: Float32Array | BigInt64Array;
  readonly dims: readonly number[];
}

export interface ModelSession {
  readonly label: string;
  readonly inputs: readonly TensorSpec[];
  readonly outputs: readonly TensorSpec[];
  /** Runs the network; outputs are copied out of the runtime and its tensors disposed. */
  run(feeds: Readonly<Record<string, HostTensor>>): Promise<Record<string, Float32Array>>;
  dispose(): Promise<void>;
}

export interface RuntimeOptions {
  /** Backends in order of preference (default: WebGPU, then WASM). */
  readonly backends?: readonly BackendName[];
  /** WASM threads; default 1 (no cross-origin isolation in the app, 2 shared cores here). */
  readonly wasmThreads?: number;
  /**
   * Use a software WebGPU adapter (SwiftShader) too. Off by default: measured here it
   * runs these networks ~20× slower than WASM (12 s against 0.5 s per window).
   */
  readonly allowSoftwareWebGPU?: boolean;
}

function errorText(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/** Why WebGPU cannot be used here, or null when an adapter is available. */
interface AdapterLike {
  readonly isFallbackAdapter?: boolean;
  readonly info?: { readonly vendor?: string; readonly architecture?: string; readonly isFallbackAdapter?: boolean };
}

async function webgpuUnavailableReason(allowSoftware: boolean): Promise<string | null> {
  const nav = (globalThis as { navigator?: { gpu?: { requestAdapter(): Promise<AdapterLike | null> } } }).navigator;
  if (typeof process !== 'undefined' && process.versions?.node && typeof window === 'undefined' && !nav?.gpu) {
    return 'WebGPU is not available under Node (onnxruntime-web runs WASM there)';
  }
  if (!nav?.gpu) return 'navigator.gpu is undefined: this browser or context has no WebGPU';
  try {
    const adapter = await nav.gpu.requestAdapter();
    if (!adapter) return 'navigator.gpu.requestAdapter() returned null: no WebGPU adapter on this machine';
    const software = adapter.info?.isFallbackAdapter ?? adapter.isFallbackAdapter ?? false;
    if (software && !allowSoftware) {
      const name = [adapter.info?.vendor, adapter.info?.architecture].filter(Boolean).join(' ') || 'unknown';
      return `the only WebGPU adapter is a software fallback (${name}), slower than WASM`;
    }
  } catch (error) {
    return `navigator.gpu.requestAdapter() failed: ${errorText(error)}`;
  }
  return null;
}

type OrtModule = typeof Ort;

const underNode = (): boolean => typeof process !== 'undefined' && Boolean(process.versions?.node) && typeof window === 'undefined';

/**
 * The runtime build for `backend`, set up: the JSEP bundle for WebGPU (it runs WASM too, so
 * a WebGPU failure falls back on it), the plain WASM bundle otherwise.
 */
async function loadRuntime(backend: BackendName, wasmThreads: number, mark = true, wasmBinary?: ArrayBuffer): Promise<OrtModule> {
  const build: OrtBuild = backend === 'webgpu' ? 'jsep' : 'plain';
  // Under Node 'onnxruntime-web' is the package's Node build; its /wasm export is the browser's.
  const runtime = build === 'jsep' || underNode() ? await import('onnxruntime-web') : await import('onnxruntime-web/wasm');
  if (mark) markJourney('gen:runtime-loaded');
  runtime.env.wasm.numThreads = wasmThreads;
  const wasmUrl = ORT_WASM_URLS[build];
  if (wasmBinary) runtime.env.wasm.wasmBinary = wasmBinary;
  else if (wasmUrl) runtime.env.wasm.wasmPaths = { wasm: wasmUrl };
  runtime.env.logLevel = 'error';
  return runtime;
}

/**
 * A session's options on `backend`. On WASM the graph optimizer is off: the exported graphs
 * are slimmed and carry their shapes already (models/danceanyway/export/onnx_export.py
 * slim_graph), its passes made no window faster, and they were most of a session's creation
 * (`npm run bench -- --filter "sessions created"`; docs/JOURNEY.md "Lean graphs"). WebGPU
 * keeps every pass (its fusions save GPU dispatches).
 */
export function sessionOptions(backend: BackendName): Ort.InferenceSession.SessionOptions {
  return {
    executionProviders: [backend],
    graphOptimizationLevel: backend === 'wasm' ? 'disabled' : 'all',
    // Warnings (e.g. shape ops placed on the CPU) would reach the page as console errors.
    logSeverityLevel: 3,
  };
}

function readMetadata(list: readonly Ort.InferenceSession.ValueMetadata[], label: string): TensorSpec[] {
  return list.map((m) => {
    if (!m.isTensor) throw new Error(`${label}: value "${m.name}" is not a tensor`);
    const dtype = m.type as string;
    return { name: m.name, dtype: dtype as TensorDtype, shape: m.shape.map((d): Dim => d) };
  });
}

class OrtModelSession implements ModelSession {
  readonly inputs: readonly TensorSpec[];
  readonly outputs: readonly TensorSpec[];
  private session: Ort.InferenceSession | null;

  constructor(
    readonly label: string,
    session: Ort.InferenceSession,
    private readonly ort: OrtModule,
  ) {
    this.session = session;
    this.inputs = readMetadata(session.inputMetadata, label);
    this.outputs = readMetadata(session.outputMetadata, label);
  }

  async run(feeds: Readonly<Record<string, HostTensor>>): Promise<Record<string, Float32Array>> {
    if (!this.session) throw new Error(`${this.label}: session already disposed`);
    const { Tensor } = this.ort;
    const tensors: Record<string, Ort.Tensor> = {};
    for (const [name, t] of Object.entries(feeds)) {
      tensors[name] = t.data instanceof BigInt64Array ? new Tensor('int64', t.data, t.dims) : new Tensor('float32', t.data, t.dims);
    }
    let results: Ort.InferenceSession.OnnxValueMapType | null = null;
    try {
      results = await this.session.run(tensors);
      const out: Record<string, Float32Array> = {};
      for (const spec of this.outputs) {
        const value = results[spec.name];
        if (!value) throw new Error(`${this.label}: output "${spec.name}" missing from the run`);
        // getData() downloads GPU outputs; the copy outlives the disposed tensor.
        const data = await value.getData();
        if (!(data instanceof Float32Array)) throw new Error(`${this.label}: output "${spec.name}" is not float32`);
        out[spec.name] = new Float32Array(data);
      }
      return out;
    } finally {
      for (const t of Object.values(tensors)) t.dispose();
      if (results) for (const t of Object.values(results)) t.dispose();
    }
  }

  async dispose(): Promise<void> {
    const session = this.session;
    this.session = null;
    await session?.release();
  }
}

/**
 * An error no other backend would mend (a model's contract violation, a network that failed
 * its check): `open` rethrows its cause instead of trying another backend.
 */
class FinalError extends Error {
  constructor(override readonly cause: unknown) {
    super(errorText(cause));
  }
}

/** The plain WASM bundle imported ahead (its script fetched and run now; nothing compiled). */
export function preloadWasmRuntime(): Promise<unknown> {
  return underNode() ? import('onnxruntime-web') : import('onnxruntime-web/wasm');
}

/**
 * One network on the WASM backend with the engine's own build and session options, for a
 * helper worker (traj.worker.ts): the same numbers as the engine's session of the same
 * graph. No fallback and no journey marks (the engine's own are the start-up's). With
 * `wasmBinary` (the runtime's .wasm, fetched before) it fetches nothing.
 */
export async function openWasmSession(label: string, bytes: Uint8Array, wasmBinary?: ArrayBuffer): Promise<ModelSession> {
  const ort = await loadRuntime('wasm', 1, false, wasmBinary);
  return new OrtModelSession(label, await ort.InferenceSession.create(bytes, sessionOptions('wasm')), ort);
}

/** An onnxruntime-web instance bound to one backend. */
export class OnnxRuntime {
  private constructor(
    readonly report: BackendReport,
    private readonly executionProvider: BackendName,
    private readonly ort: OrtModule,
  ) {}

  /**
   * Picks the first backend that can open and run every model in `probe` (the shipped
   * networks, so an operator WebGPU lacks is found now, not mid-song). Returns the
   * runtime and the opened sessions; every failed backend's reason is kept.
   */
  static async open(
    models: readonly {
      readonly label: string;
      /** The graph, or its bytes still on their way: the runtime starts meanwhile. */
      readonly bytes: Uint8Array | Promise<Uint8Array>;
      readonly warmup: Readonly<Record<string, HostTensor>>;
      /** Checks the opened graph (names, shapes); its error is final, not a reason to fall back. */
      readonly verify: (session: ModelSession) => void;
    }[],
    options: RuntimeOptions = {},
  ): Promise<{ runtime: OnnxRuntime; sessions: ModelSession[] }> {
    const order = options.backends ?? BACKEND_NAMES;
    if (order.length === 0) throw new Error(`No backend requested. Should be one or more of: ${BACKEND_NAMES.join(', ')}`);
    for (const b of order) {
      if (!BACKEND_NAMES.includes(b)) throw new Error(`Unsupported backend: ${String(b)}. Should be one of: ${BACKEND_NAMES.join(', ')}`);
    }
    let ort: OrtModule | null = null;
    const fallbacks: { backend: BackendName; reason: string }[] = [];
    for (const backend of order) {
      if (backend === 'webgpu') {
        const reason = await webgpuUnavailableReason(options.allowSoftwareWebGPU ?? false);
        markJourney('gen:probe-done');
        if (reason) {
          fallbacks.push({ backend, reason });
          continue;
        }
      }
      const sessions: ModelSession[] = [];
      // Named in the reason: "Can't create a session" alone does not say which file is broken.
      let current = '';
      try {
        ort ??= await loadRuntime(backend, options.wasmThreads ?? 1);
        for (const m of models) {
          current = m.label;
          let bytes: Uint8Array;
          try {
            bytes = await m.bytes;
          } catch (error) {
            throw new FinalError(error); // a file that failed its check is final on every backend
          }
          const session = await ort.InferenceSession.create(bytes, sessionOptions(backend));
          markJourney(`gen:session:${m.label}`);
          const wrapped = new OrtModelSession(m.label, session, ort);
          sessions.push(wrapped);
          try {
            m.verify(wrapped);
          } catch (error) {
            throw new FinalError(error);
          }
          await wrapped.run(m.warmup);
          markJourney(`gen:warmup:${m.label}`);
        }
        return { runtime: new OnnxRuntime({ backend, fallbacks }, backend, ort), sessions };
      } catch (error) {
        await Promise.all(sessions.map((s) => s.dispose()));
        if (error instanceof FinalError) throw error.cause;
        fallbacks.push({ backend, reason: `${current}: ${errorText(error)}` });
      }
    }
    throw new Error(
      `No ONNX backend could run the models. ${fallbacks.map((f) => `[${f.backend}] ${f.reason}`).join('; ')}`,
    );
  }

  /** Opens one more model on the chosen backend. */
  async createSession(label: string, bytes: Uint8Array): Promise<ModelSession> {
    const session = await this.ort.InferenceSession.create(bytes, sessionOptions(this.executionProvider));
    return new OrtModelSession(label, session, this.ort);
  }
}
