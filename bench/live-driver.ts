// Drives live mode of the built app in headless Chromium with the fake microphone fed a
// WAV (--use-file-for-fake-audio-capture: the file plays from its start when the page
// opens the microphone, and loops), and reads back what the page measured. A probe added
// before the page's own scripts records, on the page's clock (performance.now, ms):
// - every frame the live loop draws (its write of the readout's live time): the live
//   clock it drew, the AudioContext's currentTime and getOutputTimestamp(), the mode;
// - the long tasks (PerformanceObserver 'longtask', over 50 ms by definition);
// - the microphone track's settings (latency, when Chromium reports it) and the
//   AudioContext's baseLatency/outputLatency;
// - the live dance (the `livemotion` event of web/ui/listen-service.ts).
import type { Page } from 'playwright-core';
import { launchChromium, watchPage } from '../tests/helpers/browser.ts';
import type { BuiltApp } from './journey-driver.ts';

/** One frame the live loop drew. */
export interface DrawnFrame {
  /** performance.now() right after the frame's draw calls, ms. */
  readonly wallMs: number;
  /** The live clock drawn, s (0 = the microphone's first sample at the page). */
  readonly liveSeconds: number;
  readonly contextSeconds: number;
  /** getOutputTimestamp(): the context time being output, and when (ms). */
  readonly outputContextSeconds: number;
  readonly outputWallMs: number;
  /** The dancer was drawing the dance made for the music (not the idle sway). */
  readonly dancing: boolean;
}

export interface LiveRun {
  readonly frames: readonly DrawnFrame[];
  /** [startTime, duration] ms of each long task while listening. */
  readonly longTasks: readonly (readonly [number, number])[];
  /** requestAnimationFrame's rate on the page before Listen (nothing drawn): the browser's own ceiling here. */
  readonly idleFramesPerSecond: number;
  /** The Listen click, ms on the page's clock. */
  readonly listenClickMs: number;
  /** The readout's data attributes at the end (web/ui/listen-service.ts). */
  readonly readout: Readonly<Record<string, string>>;
  /** The live dance: (frames × joints × 3) world positions at 10 fps on the live clock. */
  readonly livePositions: Float32Array;
  readonly jointCount: number;
  readonly context: { readonly sampleRateHz: number; readonly baseLatencySeconds: number; readonly outputLatencySeconds: number };
  /** The microphone track's getSettings() (Chromium reports latency, sampleRate, …). */
  readonly trackSettings: Readonly<Record<string, unknown>>;
}

// Plain page code (tsx's helpers do not exist inside the page).
const PROBE = `(() => {
  const probe = { frames: [], longTasks: [], motion: null, context: null, streams: [], armed: false };
  window.__liveProbe = probe;
  try {
    new PerformanceObserver((list) => { for (const e of list.getEntries()) probe.longTasks.push([e.startTime, e.duration]); }).observe({ type: 'longtask', buffered: true });
  } catch {}
  const NativeContext = window.AudioContext;
  window.AudioContext = class extends NativeContext {
    constructor(options) { super(options); if (probe.armed) { probe.context = this; probe.armed = false; } }
  };
  const media = navigator.mediaDevices;
  if (media && media.getUserMedia) {
    const original = media.getUserMedia.bind(media);
    media.getUserMedia = async (constraints) => { const stream = await original(constraints); probe.streams.push(stream); probe.armed = true; return stream; };
  }
  const watch = () => {
    const readout = document.getElementById('live-readout');
    if (!readout) return;
    readout.addEventListener('livemotion', (event) => { probe.motion = event.detail; });
    new MutationObserver(() => {
      const now = performance.now();
      const c = probe.context;
      if (!c) return;
      const out = c.getOutputTimestamp();
      probe.frames.push([now, Number(readout.dataset.liveSeconds), c.currentTime, out.contextTime ?? NaN, out.performanceTime ?? NaN, readout.dataset.dancingSince !== undefined ? 1 : 0]);
    }).observe(readout, { attributes: true, attributeFilter: ['data-live-seconds'] });
  };
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', watch); else watch();
})()`;

interface ProbeResult {
  frames: [number, number, number, number, number, number][];
  longTasks: [number, number][];
  readout: Record<string, string>;
  positions: number[];
  jointCount: number;
  context: LiveRun['context'];
  trackSettings: Record<string, unknown>;
}

const READ_PROBE = `(() => {
  const p = window.__liveProbe;
  const m = p.motion;
  const joints = m ? m.skeleton.parents.length : 0;
  const c = p.context;
  const track = p.streams.length ? p.streams[p.streams.length - 1].getAudioTracks()[0] : null;
  return {
    frames: p.frames,
    longTasks: p.longTasks,
    readout: { ...document.getElementById('live-readout').dataset },
    positions: m ? Array.from(m.positions.subarray(0, m.frameCount * joints * 3)) : [],
    jointCount: joints,
    context: { sampleRateHz: c ? c.sampleRate : NaN, baseLatencySeconds: c ? c.baseLatency : NaN, outputLatencySeconds: c ? c.outputLatency : NaN },
    trackSettings: track ? track.getSettings() : {},
  };
})()`;

/** Fails at once with the page's alert text (a refused or missing microphone, an engine error). */
async function waitOrAlert(page: Page, condition: string, what: string, timeoutMs: number): Promise<void> {
  const handle = await page
    .waitForFunction(
      `(() => {
        const alert = document.getElementById('alert');
        if (alert && !alert.hidden && alert.textContent.trim()) return 'alert: ' + alert.textContent.trim();
        return (${condition}) ? 'ok' : false;
      })()`,
      undefined,
      { timeout: timeoutMs, polling: 100 },
    )
    .catch((error: unknown) => {
      throw new Error(`live bench: ${what} did not happen within ${timeoutMs / 1000} s (${error instanceof Error ? error.message.split('\n')[0] : String(error)})`);
    });
  const outcome = String(await handle.jsonValue());
  if (outcome !== 'ok') throw new Error(`live bench: the page showed an alert while waiting for ${what}: ${outcome.slice(7)}`);
}

/**
 * One Listen in a fresh browser: the page loads, the engine starts, Listen is pressed and
 * the page listens to `wavFile` for `listenSeconds` of its live clock. Every wait is
 * bounded; a microphone that never delivers audio fails with a message saying so.
 */
export async function runListen(app: BuiltApp, wavFile: string, listenSeconds: number): Promise<LiveRun> {
  const browser = await launchChromium({ extraArgs: ['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream', `--use-file-for-fake-audio-capture=${wavFile}`] });
  try {
    const context = await browser.newContext();
    await context.addInitScript(PROBE);
    const page = await context.newPage();
    const problems = watchPage(page);
    await page.goto(app.url, { waitUntil: 'load', timeout: 300_000 });
    await waitOrAlert(page, `performance.getEntriesByName('daw:engine:ready').length > 0`, 'the engine starting', 600_000);
    const idleFramesPerSecond = await page.evaluate<number>(`new Promise((resolve) => {
      let frames = 0;
      const t0 = performance.now();
      const tick = (now) => { if (now - t0 >= 2000) resolve(frames / ((now - t0) / 1000)); else { frames++; requestAnimationFrame(tick); } };
      requestAnimationFrame(tick);
    })`);
    const listenClickMs = await page.evaluate<number>('performance.now()');
    await page.click('#listen-button');
    await waitOrAlert(page, `!document.getElementById('live-panel').hidden`, 'the microphone opening (Listen pressed)', 60_000);
    await waitOrAlert(
      page,
      `Number(document.getElementById('live-readout').dataset.analysedSeconds ?? 0) > 0.5`,
      'the fake microphone delivering audio to the live analysis (check that --use-file-for-fake-audio-capture names a readable WAV)',
      30_000,
    );
    await waitOrAlert(page, `Number(document.getElementById('live-readout').dataset.liveSeconds ?? 0) >= ${listenSeconds}`, `${listenSeconds} s of listening`, (listenSeconds + 120) * 1000);
    const result = await page.evaluate<ProbeResult>(READ_PROBE);
    await page.click('#stop-listening');
    if (problems.list.length > 0) throw new Error(`live bench: the page reported problems: ${problems.list.join('; ')}`);
    return {
      frames: result.frames.map(([wallMs, liveSeconds, contextSeconds, outputContextSeconds, outputWallMs, dancing]) => ({ wallMs, liveSeconds, contextSeconds, outputContextSeconds, outputWallMs, dancing: dancing === 1 })),
      longTasks: result.longTasks.filter(([start]) => start >= listenClickMs),
      idleFramesPerSecond,
      listenClickMs,
      readout: result.readout,
      livePositions: Float32Array.from(result.positions),
      jointCount: result.jointCount,
      context: result.context,
      trackSettings: result.trackSettings,
    };
  } finally {
    await browser.close();
  }
}
