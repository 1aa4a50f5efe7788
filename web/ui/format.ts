// Human-readable numbers for the page.

/** 75.4 → "1:15"; 3725 → "1:02:05". Negative or non-finite times show as 0:00. */
export function formatClock(timeSeconds: number): string {
  const total = Number.isFinite(timeSeconds) && timeSeconds > 0 ? Math.floor(timeSeconds) : 0;
  const hours = Math.floor(total / 3600);
  const minutes = Math.floor((total % 3600) / 60);
  const seconds = total % 60;
  const ss = String(seconds).padStart(2, '0');
  return hours > 0 ? `${hours}:${String(minutes).padStart(2, '0')}:${ss}` : `${minutes}:${ss}`;
}

/** Spoken form for screen readers: 75 → "1 minute 15 seconds". */
export function spokenDuration(timeSeconds: number): string {
  const total = Number.isFinite(timeSeconds) && timeSeconds > 0 ? Math.floor(timeSeconds) : 0;
  const minutes = Math.floor(total / 60);
  const seconds = total % 60;
  const parts: string[] = [];
  if (minutes > 0) parts.push(`${minutes} minute${minutes === 1 ? '' : 's'}`);
  parts.push(`${seconds} second${seconds === 1 ? '' : 's'}`);
  return parts.join(' ');
}

/** 1536 → "1.5 KB", 3_200_000 → "3.1 MB". */
export function formatBytes(bytes: number): string {
  if (bytes < 1024) return `${bytes} B`;
  if (bytes < 1024 * 1024) return `${(bytes / 1024).toFixed(1)} KB`;
  return `${(bytes / (1024 * 1024)).toFixed(1)} MB`;
}

/** A file name safe for downloads, derived from the song's name: "My Song!.mp3" → "my-song". */
export function fileStem(name: string): string {
  const withoutExtension = name.replace(/\.[^.]*$/, '');
  const stem = withoutExtension
    .toLowerCase()
    .normalize('NFKD')
    .replace(/[^a-z0-9]+/g, '-')
    .replace(/^-+|-+$/g, '')
    .slice(0, 60);
  return stem || 'dance';
}
