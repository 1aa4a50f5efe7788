// Probes for the pages' microphone use (live mode's browser tests): the real getUserMedia
// runs; the streams it hands out are kept so a test can check their tracks ended.
import type { Page } from 'playwright-core';

/** From now on, every stream the page's getUserMedia gives is kept in `window.openedStreams`. */
export async function keepOpenedStreams(page: Page): Promise<void> {
  await page.evaluate(() => {
    const w = window as unknown as { openedStreams: MediaStream[] };
    w.openedStreams = [];
    const original = navigator.mediaDevices.getUserMedia.bind(navigator.mediaDevices);
    navigator.mediaDevices.getUserMedia = async (constraints) => {
      const stream = await original(constraints);
      w.openedStreams.push(stream);
      return stream;
    };
  });
}

/** Waits until the page opened a stream and every track of every stream it opened has ended. */
export async function waitForTracksEnded(page: Page, timeoutMs = 10_000): Promise<void> {
  await page.waitForFunction(() => {
    const streams = (window as unknown as { openedStreams: MediaStream[] }).openedStreams;
    return streams.length > 0 && streams.every((s) => s.getTracks().every((t) => t.readyState === 'ended'));
  }, undefined, { timeout: timeoutMs });
}
