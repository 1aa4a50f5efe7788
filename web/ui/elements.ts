// Typed access to the page's static elements (web/index.html). A missing element is a
// build mistake, so it fails loudly at start-up, naming the id.

export function byId<T extends HTMLElement>(id: string, type: { new (): T }): T {
  const element = document.getElementById(id);
  if (!(element instanceof type)) {
    throw new Error(`index.html lacks a <${type.name}> with id "${id}"`);
  }
  return element;
}

export function queryAll<T extends Element>(root: ParentNode, selector: string, type: { new (): T }): T[] {
  return Array.from(root.querySelectorAll(selector)).filter((e): e is T => e instanceof type);
}
