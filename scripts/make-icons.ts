// Renders the app icons (public/icons/*.svg, drawn by us) to the PNG sizes the web app
// manifest lists, with the project's headless Chromium. Run: npx tsx scripts/make-icons.ts
import { readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { launchChromium, repoRoot } from '../tests/helpers/browser.ts';

const ICONS: ReadonlyArray<{ svg: string; png: string; sizePx: number }> = [
  { svg: 'icon.svg', png: 'icon-192.png', sizePx: 192 },
  { svg: 'icon.svg', png: 'icon-512.png', sizePx: 512 },
  { svg: 'icon-maskable.svg', png: 'icon-maskable-512.png', sizePx: 512 },
  { svg: 'icon.svg', png: 'apple-touch-icon-180.png', sizePx: 180 },
];

async function main(): Promise<void> {
  const folder = path.join(repoRoot, 'public/icons');
  const browser = await launchChromium();
  try {
    for (const icon of ICONS) {
      const page = await browser.newPage({ viewport: { width: icon.sizePx, height: icon.sizePx } });
      const svg = await readFile(path.join(folder, icon.svg), 'utf8');
      const dataUrl = `data:image/svg+xml;base64,${Buffer.from(svg).toString('base64')}`;
      await page.setContent(`<html><body style="margin:0;background:transparent"><img src="${dataUrl}" width="${icon.sizePx}" height="${icon.sizePx}" style="display:block"></body></html>`);
      await page.waitForFunction(() => document.images[0]?.complete);
      const png = await page.screenshot({ omitBackground: true, clip: { x: 0, y: 0, width: icon.sizePx, height: icon.sizePx } });
      await writeFile(path.join(folder, icon.png), png);
      await page.close();
      console.log(`${icon.png}: ${png.length} bytes`);
    }
  } finally {
    await browser.close();
  }
}

await main();
