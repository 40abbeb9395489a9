// The page's edits of one input mesh, with undo and redo: feature edges the
// user added, detected feature edges the user erased, and orientation
// strokes. An edit state is immutable; every change makes a new one.
//
// Feature edits are kept relative to the detected features, so a new
// feature angle (a full Remesh) keeps them: the edited set is
// (detected − removed) ∪ added, and every solve sets the worker's session
// to the added and removed edges (see worker.js). Vertex ids are those of
// the mesh as loaded.

/** @typedef {{ added: Set<number>, removed: Set<number>, strokes: Float64Array[] }} EditState */

const EMPTY = Object.freeze({ added: new Set(), removed: new Set(), strokes: [] });

export class EditHistory {
  constructor() {
    this.reset(0, new Uint32Array(0));
  }

  /** A new mesh of `vertexCount` vertices whose detected feature edges are `detected` (vertex pairs): no edits, no history. */
  reset(vertexCount, detected) {
    this.n = Math.max(1, vertexCount);
    this.current = EMPTY;
    this.undoStack = [];
    this.redoStack = [];
    this.setDetected(detected);
  }

  /** The detected feature edges changed (a new feature angle); the edits stay. */
  setDetected(detected) {
    this.detected = new Set();
    for (let i = 0; i + 1 < detected.length; i += 2) this.detected.add(this.key(detected[i], detected[i + 1]));
  }

  key(a, b) {
    return a < b ? a * this.n + b : b * this.n + a;
  }

  pair(key) {
    return [Math.floor(key / this.n), key % this.n];
  }

  get canUndo() {
    return this.undoStack.length > 0;
  }

  get canRedo() {
    return this.redoStack.length > 0;
  }

  get isEmpty() {
    return isEmpty(this.current);
  }

  /** Adds feature edges (vertex pairs); false when nothing changed. */
  addFeatures(edges) {
    const added = new Set(this.current.added);
    const removed = new Set(this.current.removed);
    for (let i = 0; i + 1 < edges.length; i += 2) {
      const k = this.key(edges[i], edges[i + 1]);
      if (removed.has(k)) removed.delete(k);
      else if (!this.detected.has(k)) added.add(k);
    }
    return this.#push({ ...this.current, added, removed });
  }

  /** Erases feature edges (vertex pairs), detected or added; false when nothing changed. */
  eraseFeatures(edges) {
    const added = new Set(this.current.added);
    const removed = new Set(this.current.removed);
    for (let i = 0; i + 1 < edges.length; i += 2) {
      const k = this.key(edges[i], edges[i + 1]);
      if (added.has(k)) added.delete(k);
      else if (this.detected.has(k)) removed.add(k);
    }
    return this.#push({ ...this.current, added, removed });
  }

  /** Adds a stroke (flat xyz, at least two points). */
  addStroke(stroke) {
    return this.#push({ ...this.current, strokes: [...this.current.strokes, stroke] });
  }

  /** Drops every edit (one undo step). */
  clear() {
    return this.#push(EMPTY);
  }

  undo() {
    if (!this.undoStack.length) return false;
    this.redoStack.push(this.current);
    this.current = this.undoStack.pop();
    return true;
  }

  redo() {
    if (!this.redoStack.length) return false;
    this.undoStack.push(this.current);
    this.current = this.redoStack.pop();
    return true;
  }

  #push(next) {
    if (same(next, this.current)) return false;
    this.undoStack.push(this.current);
    this.redoStack = [];
    this.current = next;
    return true;
  }

  /** Whether the feature set differs from the detected one. */
  get editsFeatures() {
    return this.current.added.size > 0 || this.current.removed.size > 0;
  }

  /** The edited feature set, sorted, as vertex pairs. */
  featureEdges() {
    const keys = [...this.detected].filter((k) => !this.current.removed.has(k));
    keys.push(...this.current.added);
    return this.#pairs(keys);
  }

  /** The added edges as vertex pairs (drawn as an overlay). */
  addedEdges() {
    return this.#pairs([...this.current.added]);
  }

  #pairs(keys) {
    keys.sort((a, b) => a - b);
    const out = new Uint32Array(2 * keys.length);
    keys.forEach((k, i) => out.set(this.pair(k), 2 * i));
    return out;
  }

  /**
   * What the pipeline worker needs to apply the edits: the added and
   * removed edges (vertex pairs, sorted) and the strokes.
   */
  payload() {
    return {
      added: this.#pairs([...this.current.added]),
      removed: this.#pairs([...this.current.removed]),
      strokes: this.current.strokes.map((s) => s.slice()),
    };
  }

  /** The edited feature set in the CLI's `--features FILE` format (use with --replace-features). */
  featuresText(name = 'mesh') {
    const e = this.featureEdges();
    const lines = [
      `# ricciquad feature edges of ${name}: one "i j" pair of 0-based vertex ids per line`,
      `# (the detected features with the page's edits: ${this.current.added.size} added, ${this.current.removed.size} erased)`,
      '# CLI: ricciquad remesh MESH --features THIS_FILE --replace-features',
    ];
    for (let i = 0; i < e.length; i += 2) lines.push(`${e[i]} ${e[i + 1]}`);
    return `${lines.join('\n')}\n`;
  }

  /** The strokes in the CLI's `--strokes FILE` format: one polyline per line, x y z x y z … */
  strokesText(name = 'mesh') {
    const lines = [`# ricciquad orientation strokes of ${name}: one polyline per line, x y z x y z … (CLI: --strokes THIS_FILE)`];
    for (const s of this.current.strokes) lines.push(Array.from(s, String).join(' '));
    return `${lines.join('\n')}\n`;
  }

  /** A short description, e.g. "2 feature edges added, 1 stroke". */
  summary() {
    const { added, removed, strokes } = this.current;
    const parts = [];
    const plural = (n, word) => `${n} ${word}${n === 1 ? '' : 's'}`;
    if (added.size) parts.push(`${plural(added.size, 'feature edge')} added`);
    if (removed.size) parts.push(`${plural(removed.size, 'feature edge')} erased`);
    if (strokes.length) parts.push(plural(strokes.length, 'stroke'));
    return parts.length ? parts.join(', ') : 'No edits.';
  }
}

function isEmpty(s) {
  return !s.added.size && !s.removed.size && !s.strokes.length;
}

function same(a, b) {
  if (a === b) return true;
  if (a.added.size !== b.added.size || a.removed.size !== b.removed.size || a.strokes.length !== b.strokes.length) return false;
  for (const k of a.added) if (!b.added.has(k)) return false;
  for (const k of a.removed) if (!b.removed.has(k)) return false;
  return a.strokes.every((s, i) => s === b.strokes[i]);
}
