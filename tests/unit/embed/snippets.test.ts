import { describe, expect, it } from 'vitest';
import { elementSnippet, embedUrl, escapeAttribute, iframeSnippet, npmSnippets, scriptSnippet, tarballName, type SnippetOptions } from '../../../web/embed/snippets.ts';
import { parseWidgetOptions } from '../../../web/embed/options.ts';

const OPTIONS: SnippetOptions = {
  src: 'https://example.org/songs/my song.mp3',
  character: 'stick',
  seed: '7',
  autoplay: false,
  controls: true,
  models: '',
  widthPx: 480,
  heightPx: 360,
};

describe('embed snippets', () => {
  it('the script snippet is one module script tag and one element with the chosen attributes', () => {
    expect(scriptSnippet('https://dance.example/lib/dance-anyway.js', OPTIONS)).toBe(
      '<script type="module" src="https://dance.example/lib/dance-anyway.js"></script>\n' +
        '<dance-anyway src="https://example.org/songs/my song.mp3" character="stick" seed="7" controls style="width: 480px; height: 360px"></dance-anyway>',
    );
  });

  it('user text cannot break out of an attribute', () => {
    const hostile = { ...OPTIONS, src: 'x" onload="alert(1)<b>&' };
    const snippet = scriptSnippet('https://dance.example/lib/dance-anyway.js', hostile);
    expect(snippet).toContain('src="x&quot; onload=&quot;alert(1)&lt;b&gt;&amp;"');
    expect(escapeAttribute('a"b')).toBe('a&quot;b');
    expect(iframeSnippet('https://dance.example/embed.html', hostile)).not.toMatch(/" onload="/);
  });

  it('the iframe URL carries the same options as query parameters, which the embed page reads back as the element would', () => {
    const url = embedUrl('https://dance.example/embed.html', { ...OPTIONS, autoplay: true });
    const params = new URL(url).searchParams;
    const parsed = parseWidgetOptions((name) => params.get(name), 'https://dance.example/embed.html', 'https://dance.example/models/');
    expect(parsed).toEqual({
      src: 'https://example.org/songs/my%20song.mp3',
      character: { kind: 'stick' },
      seed: 7,
      edits: null,
      autoplay: true,
      controls: true,
      listen: false,
      modelsUrl: 'https://dance.example/models/',
    });
    expect(iframeSnippet('https://dance.example/embed.html', OPTIONS)).toMatch(/^<iframe src="https:\/\/dance\.example\/embed\.html\?src=[^"]+" width="480" height="360" title="[^"]+" allow="autoplay"/);
  });
});

describe('the npm snippets', () => {
  it('pack in the repository, install the tarball of this version, import once, then the same element as the script snippet without its script tag', () => {
    const npm = npmSnippets('1.2.3', OPTIONS);
    expect(npm.pack).toBe('npm install && npm run build:package && npm pack ./dist/package');
    expect(npm.installTarball).toBe('npm install <path-to-the-repository>/dance-anyway-1.2.3.tgz');
    expect(tarballName('1.2.3')).toBe('dance-anyway-1.2.3.tgz');
    expect(npm.install).toBe('npm install dance-anyway');
    expect(npm.importLine).toBe("import 'dance-anyway';");
    expect(npm.element).toBe(elementSnippet(OPTIONS));
    expect(scriptSnippet('https://dance.example/lib/dance-anyway.js', OPTIONS).split('\n')[1]).toBe(npm.element);
  });
});
