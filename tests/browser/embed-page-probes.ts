// What the widget tests read from a page: computed styles of the page's own elements and
// of the widget's shadow internals, a widget's song time and the pose it drew, and how
// much two shots differ.
import { inflateSync } from 'node:zlib';
import type { Page } from 'playwright-core';
import { largestPointMove } from '../helpers/dance-motion.ts';

const STYLE_PROPERTIES = Object.freeze([
  'color', 'background-color', 'font-family', 'font-size', 'font-weight', 'line-height',
  'margin-top', 'margin-left', 'padding-top', 'padding-left', 'border-top-width', 'border-top-style', 'border-top-color',
  'display', 'box-sizing', 'text-transform', 'letter-spacing',
]);

/** Computed styles and boxes of the page's own elements (html, body and what the page holds). */
export async function pageStyleSnapshot(page: Page): Promise<Record<string, Record<string, string>>> {
  return page.evaluate((properties) => {
    const out: Record<string, Record<string, string>> = {};
    const targets: Array<[string, Element | null]> = [
      ['html', document.documentElement],
      ['body', document.body],
      ['h1', document.querySelector('h1')],
      ['p.lead', document.querySelector('p.lead')],
      ['button.page-button', document.querySelector('button.page-button')],
    ];
    for (const [name, element] of targets) {
      if (!element) continue;
      const style = getComputedStyle(element);
      const rect = element.getBoundingClientRect();
      out[name] = Object.fromEntries(properties.map((p) => [p, style.getPropertyValue(p)]));
      out[name].box = `${rect.x},${rect.y},${rect.width},${rect.height}`;
    }
    return out;
  }, [...STYLE_PROPERTIES]);
}

/** Computed styles of the widget's internals (shadow root of `#id`). */
export async function shadowStyleSnapshot(page: Page, id: string): Promise<Record<string, Record<string, string>>> {
  return page.evaluate(([hostId, properties]) => {
    const root = document.getElementById(hostId)?.shadowRoot;
    if (!root) throw new Error(`#${hostId} has no shadow root`);
    const out: Record<string, Record<string, string>> = {};
    for (const selector of ['.root', '.viewport', 'canvas', '.status', '.status p', '.controls', 'button.play', 'input.seek', '.time', 'button.big-play']) {
      const element = root.querySelector(selector);
      if (!element) throw new Error(`no ${selector} inside #${hostId}`);
      const style = getComputedStyle(element);
      out[selector] = Object.fromEntries(properties.map((p) => [p, style.getPropertyValue(p)]));
    }
    return out;
  }, [id, [...STYLE_PROPERTIES]] as const);
}

/** A widget's `pose` as read from the page (the typed array as a plain array). */
export interface WidgetPose {
  readonly timeSeconds: number;
  readonly jointNames: readonly string[];
  readonly positionsMetres: readonly number[];
}

/** Waits until widget `#id` has drawn a frame past `seconds` of its song; returns that pose. */
export async function waitForWidgetPose(page: Page, id: string, seconds: number, timeoutMs = 30_000): Promise<WidgetPose> {
  type PosedWidget = HTMLElement & { pose: { timeSeconds: number; jointNames: readonly string[]; positionsMetres: Float32Array } | null };
  const handle = await page.waitForFunction(
    ([hostId, t]) => {
      const pose = (document.getElementById(hostId) as PosedWidget | null)?.pose;
      return pose && pose.timeSeconds > t ? { timeSeconds: pose.timeSeconds, jointNames: pose.jointNames, positionsMetres: Array.from(pose.positionsMetres) } : null;
    },
    [id, seconds] as const,
    { timeout: timeoutMs, polling: 50 },
  ).catch(async (error: unknown) => {
    const drawn = await page.evaluate((hostId) => (document.getElementById(hostId) as PosedWidget | null)?.pose?.timeSeconds ?? null, id);
    throw new Error(`widget #${id} drew no frame past ${seconds} s (last drawn: ${drawn} s): ${String(error)}`);
  });
  return (await handle.jsonValue()) as WidgetPose;
}

/** The largest distance any joint lies apart in two poses of one skeleton, metres. */
export function largestJointMoveMetres(a: WidgetPose, b: WidgetPose): number {
  return largestPointMove(a.positionsMetres, b.positionsMetres);
}

/** Fraction of pixels (0..1) whose largest channel difference exceeds 16 of 255 (PNGs decoded in Node). */
export function canvasDifference(a: Buffer, b: Buffer): number {
  const x = decodePng(a);
  const y = decodePng(b);
  if (x.width !== y.width || x.height !== y.height) return 1;
  let differing = 0;
  for (let i = 0; i < x.rgba.length; i += 4) {
    const d = Math.max(Math.abs(x.rgba[i] - y.rgba[i]), Math.abs(x.rgba[i + 1] - y.rgba[i + 1]), Math.abs(x.rgba[i + 2] - y.rgba[i + 2]));
    if (d > 16) differing++;
  }
  return differing / (x.width * x.height);
}

/** The 8-bit RGB/RGBA, non-interlaced PNGs Chromium's screenshots are. */
function decodePng(png: Buffer): { width: number; height: number; rgba: Uint8Array } {
  let offset = 8;
  let width = 0;
  let height = 0;
  let channels = 4;
  const idat: Buffer[] = [];
  while (offset < png.length) {
    const length = png.readUInt32BE(offset);
    const type = png.toString('latin1', offset + 4, offset + 8);
    const data = png.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('decodePng: only 8-bit non-interlaced PNGs');
      channels = data[9] === 6 ? 4 : data[9] === 2 ? 3 : 0;
      if (!channels) throw new Error(`decodePng: colour type ${data[9]} not handled`);
    } else if (type === 'IDAT') idat.push(data);
    offset += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = new Uint8Array(height * stride);
  for (let row = 0; row < height; row++) {
    const filter = raw[row * (stride + 1)];
    const src = raw.subarray(row * (stride + 1) + 1, (row + 1) * (stride + 1));
    const out = pixels.subarray(row * stride, (row + 1) * stride);
    const prev = row > 0 ? pixels.subarray((row - 1) * stride, row * stride) : null;
    for (let i = 0; i < stride; i++) {
      const left = i >= channels ? out[i - channels] : 0;
      const up = prev ? prev[i] : 0;
      const upLeft = prev && i >= channels ? prev[i - channels] : 0;
      let value = src[i];
      if (filter === 1) value += left;
      else if (filter === 2) value += up;
      else if (filter === 3) value += (left + up) >> 1;
      else if (filter === 4) {
        const p = left + up - upLeft;
        const pa = Math.abs(p - left);
        const pb = Math.abs(p - up);
        const pc = Math.abs(p - upLeft);
        value += pa <= pb && pa <= pc ? left : pb <= pc ? up : upLeft;
      }
      out[i] = value & 0xff;
    }
  }
  const rgba = new Uint8Array(width * height * 4);
  for (let p = 0; p < width * height; p++) {
    rgba[p * 4] = pixels[p * channels];
    rgba[p * 4 + 1] = pixels[p * channels + 1];
    rgba[p * 4 + 2] = pixels[p * channels + 2];
    rgba[p * 4 + 3] = channels === 4 ? pixels[p * channels + 3] : 255;
  }
  return { width, height, rgba };
}
