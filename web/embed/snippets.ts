// The copy-paste snippets the docs page shows: built as text (the page puts them in with
// textContent), every user value escaped for an HTML attribute. Pure: unit-tested.
export interface SnippetOptions {
  /** Absolute URL of the song. */
  readonly src: string;
  readonly character: string;
  readonly seed: string;
  readonly autoplay: boolean;
  readonly controls: boolean;
  /** Models folder; empty = the default beside the library. */
  readonly models: string;
  readonly widthPx: number;
  readonly heightPx: number;
}

/** Escapes text for a double-quoted HTML attribute value. */
export function escapeAttribute(value: string): string {
  return value.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
}

function valueAttributes(options: SnippetOptions): Array<[string, string]> {
  const out: Array<[string, string]> = [['src', options.src]];
  if (options.character.trim() && options.character.trim() !== 'default') out.push(['character', options.character.trim()]);
  if (options.seed.trim()) out.push(['seed', options.seed.trim()]);
  if (options.models.trim()) out.push(['models', options.models.trim()]);
  return out;
}

/** `<dance-anyway …>` with the chosen attributes and size. */
export function elementSnippet(options: SnippetOptions): string {
  const attributes = valueAttributes(options).map(([name, value]) => ` ${name}="${escapeAttribute(value)}"`);
  if (options.autoplay) attributes.push(' autoplay');
  if (options.controls) attributes.push(' controls');
  const style = ` style="width: ${Math.round(options.widthPx)}px; height: ${Math.round(options.heightPx)}px"`;
  return `<dance-anyway${attributes.join('')}${style}></dance-anyway>`;
}

/** `<script type="module" src=…>` + `<dance-anyway …>`. */
export function scriptSnippet(libraryUrl: string, options: SnippetOptions): string {
  return [`<script type="module" src="${escapeAttribute(libraryUrl)}"></script>`, elementSnippet(options)].join('\n');
}

/** The npm package's name (packages/dance-anyway/package.template.json). */
export const PACKAGE_NAME = 'dance-anyway';

/**
 * The npm section's commands. The package is made from this repository (the tarball is
 * named by the one version, the root package.json's) and installed into the site from
 * that file; `install` is the same once the package is on the registry.
 */
export interface NpmSnippets {
  /** In a clone of this repository: build the package and pack it into a tarball there. */
  readonly pack: string;
  /** In the site's folder: install that tarball (the repository's path is the site's to fill in). */
  readonly installTarball: string;
  /** From the registry, once the package is published there. */
  readonly install: string;
  /** One line in the site's code; it defines the element. */
  readonly importLine: string;
  readonly element: string;
}

export function tarballName(version: string): string {
  return `${PACKAGE_NAME}-${version}.tgz`;
}

export function npmSnippets(version: string, options: SnippetOptions): NpmSnippets {
  return {
    pack: 'npm install && npm run build:package && npm pack ./dist/package',
    installTarball: `npm install <path-to-the-repository>/${tarballName(version)}`,
    install: `npm install ${PACKAGE_NAME}`,
    importLine: `import '${PACKAGE_NAME}';`,
    element: elementSnippet(options),
  };
}

/** The embed page's URL for these options (query parameters of the same names). */
export function embedUrl(embedPageUrl: string, options: SnippetOptions): string {
  const url = new URL(embedPageUrl);
  for (const [name, value] of valueAttributes(options)) url.searchParams.set(name, value);
  if (options.autoplay) url.searchParams.set('autoplay', '1');
  if (options.controls) url.searchParams.set('controls', '1');
  return url.href;
}

/** `<iframe src="…embed.html?…">` for sites that cannot add scripts. */
export function iframeSnippet(embedPageUrl: string, options: SnippetOptions): string {
  const src = embedUrl(embedPageUrl, options);
  return (
    `<iframe src="${escapeAttribute(src)}" width="${Math.round(options.widthPx)}" height="${Math.round(options.heightPx)}"` +
    // No style attribute: a host page's CSP (style-src) may forbid inline styles.
    ` title="A dancer moving to a song" allow="autoplay" loading="lazy"></iframe>`
  );
}
