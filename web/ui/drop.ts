// Drag-and-drop anywhere on the page. Songs and rigs are told apart by their type and
// extension; the overlay shows while a file is dragged over the window.

const RIG_EXTENSIONS = /\.(glb|gltf|vrm)$/i;

export function isRigFile(file: File): boolean {
  return RIG_EXTENSIONS.test(file.name) || file.type === 'model/gltf-binary' || file.type === 'model/gltf+json';
}

export interface DropHandlers {
  onSong(file: File): void;
  onRig(file: File): void;
}

/** Installs the page-wide handlers; returns a function that removes them. */
export function installPageDrop(target: Window, overlay: HTMLElement, handlers: DropHandlers): () => void {
  // dragenter/dragleave fire for every child element; a counter tells when the drag left the page.
  let depth = 0;
  const carriesFiles = (event: DragEvent): boolean => Array.from(event.dataTransfer?.types ?? []).includes('Files');
  const onDragEnter = (event: DragEvent): void => {
    if (!carriesFiles(event)) return;
    event.preventDefault();
    depth++;
    overlay.hidden = false;
  };
  const onDragOver = (event: DragEvent): void => {
    if (!carriesFiles(event)) return;
    event.preventDefault();
    if (event.dataTransfer) event.dataTransfer.dropEffect = 'copy';
  };
  const onDragLeave = (): void => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) overlay.hidden = true;
  };
  const onDrop = (event: DragEvent): void => {
    if (!carriesFiles(event)) return;
    event.preventDefault();
    depth = 0;
    overlay.hidden = true;
    const file = event.dataTransfer?.files[0];
    if (!file) return;
    if (isRigFile(file)) handlers.onRig(file);
    else handlers.onSong(file);
  };
  target.addEventListener('dragenter', onDragEnter);
  target.addEventListener('dragover', onDragOver);
  target.addEventListener('dragleave', onDragLeave);
  target.addEventListener('drop', onDrop);
  return () => {
    target.removeEventListener('dragenter', onDragEnter);
    target.removeEventListener('dragover', onDragOver);
    target.removeEventListener('dragleave', onDragLeave);
    target.removeEventListener('drop', onDrop);
  };
}
