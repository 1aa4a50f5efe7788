// Fetches a file the widget was pointed at (song, character), reporting 0..1 as bytes
// arrive; every failure names the URL and says what to check.

export async function fetchBytes(
  url: string,
  what: string,
  attribute: string,
  signal: AbortSignal,
  onProgress: (fraction: number) => void = () => undefined,
): Promise<ArrayBuffer> {
  let response: Response;
  try {
    response = await fetch(url, { signal });
  } catch (error) {
    if (signal.aborted) throw error;
    throw new Error(
      `Could not load the ${what} ${url} (${error instanceof Error ? error.message : String(error)}). Check the ${attribute} attribute; a file on another site must allow this page with CORS.`,
    );
  }
  if (!response.ok) throw new Error(`Could not load the ${what} ${url}: HTTP ${response.status}. Check the ${attribute} attribute.`);
  const total = Number(response.headers.get('content-length') ?? 0);
  if (!response.body || !(total > 0)) {
    const bytes = await response.arrayBuffer();
    onProgress(1);
    return bytes;
  }
  // Streamed, so a large song shows progress; chunks are joined once at the end.
  const reader = response.body.getReader();
  const chunks: Uint8Array[] = [];
  let received = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    received += value.byteLength;
    onProgress(Math.min(1, received / total));
  }
  const bytes = new Uint8Array(received);
  let offset = 0;
  for (const chunk of chunks) {
    bytes.set(chunk, offset);
    offset += chunk.byteLength;
  }
  onProgress(1);
  return bytes.buffer;
}
