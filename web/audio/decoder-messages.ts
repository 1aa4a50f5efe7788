// The WebAssembly decoders under Node (mpg123, libFLAC, the Ogg parsers) print each
// problem on the console: one line per bad frame, 150 for a damaged MP3, some with a
// prefix of theirs ("mpg123-decoder: -1 MPG123_ERR"), some straight from the C library's
// stderr ("Truncating stereo boundary to sideband limit."). While a decode runs, the
// lines printed from the decoders' code (told by the caller's stack) are collected
// instead and summarised once ("MPG123_ERR ×151"); anything else still prints.

const DECODER_PREFIX = /^(mpg123-decoder|@wasm-audio-decoders\/\w+|codec-parser)\b/;
const DECODER_CODE = /node_modules[\\/](mpg123-decoder|@wasm-audio-decoders|@audio[\\/]decode|codec-parser|ogg-opus-decoder|opus-decoder)[\\/]|wasm:\/\//;

const METHODS = ['error', 'warn', 'log', 'info'] as const;
type ConsoleMethod = (...args: unknown[]) => void;

const collectors = new Set<DecoderMessages>();
let original: Record<(typeof METHODS)[number], ConsoleMethod> | null = null;

function fromDecoder(first: unknown): boolean {
  if (typeof first === 'string' && DECODER_PREFIX.test(first)) return true;
  return DECODER_CODE.test(new Error().stack ?? '');
}

function intercept(method: ConsoleMethod): ConsoleMethod {
  return (...args: unknown[]) => {
    if (fromDecoder(args[0])) {
      // Concurrent decodes cannot tell whose line it is: each running decode notes it.
      for (const collector of collectors) collector.note(args.map(String).join(' '));
      return;
    }
    method(...args);
  };
}

export class DecoderMessages {
  private readonly counts = new Map<string, number>();
  total = 0;

  note(line: string): void {
    this.total++;
    const text = line.replace(DECODER_PREFIX, '').replace(/^[:\s]+/, '').replace(/\s+/g, ' ').trim();
    this.counts.set(text, (this.counts.get(text) ?? 0) + 1);
  }

  /** '' when the decoder said nothing; else its messages with counts, the most frequent first. */
  summary(): string {
    if (this.total === 0) return '';
    const sorted = [...this.counts].sort((a, b) => b[1] - a[1]);
    const shown = sorted.slice(0, 3).map(([text, n]) => (n > 1 ? `${text} ×${n}` : text));
    return `${this.total} decoder message${this.total === 1 ? '' : 's'}: ${shown.join('; ')}${sorted.length > 3 ? '; …' : ''}`;
  }
}

/** Runs `work` with the decoders' console lines collected into the DecoderMessages it is given. */
export async function withDecoderMessages<T>(work: (messages: DecoderMessages) => Promise<T>): Promise<T> {
  const messages = new DecoderMessages();
  if (collectors.size === 0) {
    const saved = { error: console.error, warn: console.warn, log: console.log, info: console.info };
    for (const name of METHODS) console[name] = intercept(saved[name]);
    original = saved;
  }
  collectors.add(messages);
  try {
    return await work(messages);
  } finally {
    collectors.delete(messages);
    if (collectors.size === 0 && original) {
      for (const name of METHODS) console[name] = original[name];
      original = null;
    }
  }
}
