// Helpers shared by the app page's browser tests (tests/browser/app-*.test.ts).
import type { Page } from 'playwright-core';

/** Waits until the dance engine reports its backend (models loaded, workers started). */
export async function waitForEngine(page: Page, timeoutMs = 90_000): Promise<string> {
  await page.waitForFunction(() => {
    const state = document.body.dataset.engine;
    return state === 'ready' || state === 'error';
  }, undefined, { timeout: timeoutMs });
  const state = await page.evaluate(() => document.body.dataset.engine);
  if (state !== 'ready') {
    const alert = await page.textContent('#alert');
    throw new Error(`the engine did not start: ${alert ?? '(no message)'}`);
  }
  return (await page.textContent('#backend-badge')) ?? '';
}

/** Waits until the whole dance is generated (exports enabled). */
export async function waitForDance(page: Page, timeoutMs = 110_000): Promise<void> {
  await page.waitForFunction(() => {
    const alert = document.getElementById('alert');
    if (alert && !alert.hidden) return true;
    const bvh = document.querySelector<HTMLButtonElement>('button[data-export="bvh"]');
    return bvh !== null && !bvh.disabled;
  }, undefined, { timeout: timeoutMs, polling: 200 });
  const alert = await page.$eval('#alert', (el) => (el as HTMLElement).hidden ? null : el.textContent);
  if (alert) throw new Error(`the page reported: ${alert}`);
}

/** Drops a file that is already in the page (as `window[globalName]`) onto the page body. */
export async function dropFileFromWindow(page: Page, globalName: string): Promise<void> {
  const transfer = await page.evaluateHandle((name) => {
    const file = (window as unknown as Record<string, File>)[name];
    const data = new DataTransfer();
    data.items.add(file);
    return data;
  }, globalName);
  for (const type of ['dragenter', 'dragover', 'drop']) {
    await page.dispatchEvent('body', type, { dataTransfer: transfer });
  }
}

/** The song position the timeline slider reports, seconds. */
export async function timelineSeconds(page: Page): Promise<number> {
  return Number(await page.getAttribute('.timeline', 'aria-valuenow'));
}

/** A PNG of the 3D view only. */
export async function viewportShot(page: Page): Promise<Buffer> {
  return page.locator('#viewport canvas').screenshot({ animations: 'disabled' });
}

/** Every interactive node in Chromium's accessibility tree, with its computed name. */
export async function interactiveNames(page: Page): Promise<Array<{ role: string; name: string }>> {
  const client = await page.context().newCDPSession(page);
  const { nodes } = (await client.send('Accessibility.getFullAXTree')) as {
    nodes: Array<{ ignored: boolean; role?: { value?: string }; name?: { value?: string } }>;
  };
  await client.detach();
  const interactive = new Set(['button', 'radio', 'checkbox', 'combobox', 'slider', 'textbox', 'link', 'spinbutton', 'menuitem', 'tab']);
  return nodes
    .filter((n) => !n.ignored && interactive.has(String(n.role?.value)))
    .map((n) => ({ role: String(n.role?.value), name: String(n.name?.value ?? '').trim() }));
}

/**
 * A PNG of the 3D view once it has stopped changing (the follow camera eases towards
 * the dancer over a few frames after a seek). Polls frames; never waits a fixed time.
 */
export async function settledViewportShot(page: Page, maxShots = 40): Promise<Buffer> {
  let previous = await viewportShot(page);
  for (let i = 0; i < maxShots; i++) {
    const next = await viewportShot(page);
    if (next.equals(previous)) return next;
    previous = next;
  }
  throw new Error(`the 3D view kept changing over ${maxShots} frames while the song was paused`);
}

/**
 * While the song plays: shots of the 3D view at song times `from`, `from + step`, … (per
 * the timeline's clock, never a wall-clock wait), each with the time it was taken at.
 */
export async function viewportShotsWhilePlaying(page: Page, fromSeconds: number, stepSeconds: number, count: number): Promise<Array<{ shot: Buffer; seconds: number }>> {
  const shots: Array<{ shot: Buffer; seconds: number }> = [];
  let next = fromSeconds;
  for (let i = 0; i < count; i++) {
    await page.waitForFunction((t) => Number(document.querySelector('.timeline')?.getAttribute('aria-valuenow')) >= t, next, { timeout: 30_000, polling: 50 });
    const shot = await viewportShot(page);
    const seconds = await timelineSeconds(page);
    shots.push({ shot, seconds });
    next = seconds + stepSeconds;
  }
  return shots;
}

/** Fraction of pixels (0..1) that differ by more than `threshold` (0..255) in any channel. */
export async function imageDifference(page: Page, a: Buffer, b: Buffer, threshold = 24): Promise<number> {
  return page.evaluate(async ([pngA, pngB, limit]) => {
    const pixels = async (base64: string): Promise<ImageData> => {
      const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const g = canvas.getContext('2d')!;
      g.drawImage(bitmap, 0, 0);
      return g.getImageData(0, 0, bitmap.width, bitmap.height);
    };
    const [x, y] = await Promise.all([pixels(pngA), pixels(pngB)]);
    if (x.width !== y.width || x.height !== y.height) return 1;
    let differing = 0;
    for (let i = 0; i < x.data.length; i += 4) {
      if (Math.abs(x.data[i] - y.data[i]) > limit || Math.abs(x.data[i + 1] - y.data[i + 1]) > limit || Math.abs(x.data[i + 2] - y.data[i + 2]) > limit) differing++;
    }
    return differing / (x.width * x.height);
  }, [a.toString('base64'), b.toString('base64'), threshold] as const);
}
