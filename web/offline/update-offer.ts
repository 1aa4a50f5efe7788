// "A new version is ready" toast, in its own shadow root (so it works on any of our pages
// without their styles, and under CSP: adopted sheet, no inline style attributes).
const CSS = `
.toast { position: fixed; inset-inline-end: 16px; inset-block-end: 16px; z-index: 2147483647; display: flex;
  gap: 10px; align-items: center; max-inline-size: min(420px, calc(100vw - 32px)); padding: 10px 12px;
  border-radius: 10px; background: #23262e; color: #eef0f4; box-shadow: 0 6px 24px rgba(0,0,0,.4);
  font: 14px/1.4 system-ui, sans-serif; }
p { margin: 0; flex: 1; }
button { font: 600 13px/1 system-ui, sans-serif; padding: 8px 12px; border-radius: 999px; border: 0; cursor: pointer; }
.reload { background: #ff7a59; color: #15171c; }
.later { background: transparent; color: #eef0f4; border: 1px solid #5b606c; }
button:focus-visible { outline: 2px solid #ffd2c4; outline-offset: 2px; }
`;

export function showUpdateOffer(accept: () => void): void {
  if (document.querySelector('[data-danceanyway-update]')) return;
  const host = document.createElement('div');
  host.dataset.danceanywayUpdate = '';
  const shadow = host.attachShadow({ mode: 'open' });
  const sheet = new CSSStyleSheet();
  sheet.replaceSync(CSS);
  shadow.adoptedStyleSheets = [sheet];
  const toast = document.createElement('div');
  toast.className = 'toast';
  toast.setAttribute('role', 'status');
  const text = document.createElement('p');
  text.textContent = 'A new version of DanceAnyWay is ready.';
  const reload = document.createElement('button');
  reload.type = 'button';
  reload.className = 'reload';
  reload.textContent = 'Reload to update';
  reload.addEventListener('click', () => {
    reload.disabled = true;
    accept();
  });
  const later = document.createElement('button');
  later.type = 'button';
  later.className = 'later';
  later.textContent = 'Later';
  later.addEventListener('click', () => host.remove());
  toast.append(text, reload, later);
  shadow.append(toast);
  document.body.append(host);
}
