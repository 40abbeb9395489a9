// Camera controls: pointer, wheel and key events on a canvas, turned into the
// viewer's camera moves. The viewer itself may live in the render worker,
// which sees no DOM events, so the moves are handed to `move(op, ...args)`
// with op one of 'orbit' (dx, dy), 'pan' (dx, dy), 'zoom' (factor), 'frame'.
//
// Drag orbits (a flat viewer pans); right/middle drag or Shift+drag pans, as
// do two fingers; the wheel and a pinch zoom. Keyboard on the focused
// canvas: arrows orbit, Shift+arrows pan, +/− zoom, 0 resets the view.
//
// With an edit tool active (`tool.active()`), a plain left drag or click
// goes to the tool instead, as tool.down / tool.drag / tool.up with CSS
// pixel coordinates in the canvas; right drag then orbits, and middle or
// Shift+drag pans.

/** A press that moves less than this many CSS pixels is a click. */
const CLICK_SLOP = 4;

/**
 * @param {HTMLCanvasElement} canvas
 * @param {(op: 'orbit' | 'pan' | 'zoom' | 'frame', ...args: number[]) => void} move
 * @param {{ active(): boolean, down(x: number, y: number): void, drag(x: number, y: number): void, up(x: number, y: number, dragged: boolean): void }} [tool]
 */
export function listen(canvas, move, tool = null) {
  const pointers = new Map();
  let pinch = null;
  let stroke = null; // the tool's press: { id, x0, y0, dragged }
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    const editing = tool?.active();
    if (editing && e.button === 0 && !e.shiftKey && !pointers.size && !stroke) {
      stroke = { id: e.pointerId, x0: e.offsetX, y0: e.offsetY, dragged: false };
      tool.down(e.offsetX, e.offsetY);
      return;
    }
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: editing ? e.button === 1 || e.shiftKey : e.button !== 0 || e.shiftKey });
    pinch = null;
  });
  const up = (e) => {
    if (stroke?.id === e.pointerId) {
      const s = stroke;
      stroke = null;
      tool.up(e.offsetX, e.offsetY, s.dragged);
      return;
    }
    pointers.delete(e.pointerId);
    pinch = null;
  };
  canvas.addEventListener('pointerup', up);
  canvas.addEventListener('pointercancel', up);
  canvas.addEventListener('pointermove', (e) => {
    if (stroke?.id === e.pointerId) {
      if (Math.hypot(e.offsetX - stroke.x0, e.offsetY - stroke.y0) > CLICK_SLOP) stroke.dragged = true;
      if (stroke.dragged) tool.drag(e.offsetX, e.offsetY);
      return;
    }
    const p = pointers.get(e.pointerId);
    if (!p) return;
    const dx = e.clientX - p.x;
    const dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    if (pointers.size === 1) {
      move(p.pan ? 'pan' : 'orbit', dx, dy);
    } else if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const now = { d: Math.hypot(a.x - b.x, a.y - b.y), x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 };
      if (pinch) {
        if (now.d > 0) move('zoom', pinch.d / now.d);
        move('pan', now.x - pinch.x, now.y - pinch.y);
      }
      pinch = now;
    }
  });
  canvas.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      move('zoom', Math.exp(e.deltaY * (e.deltaMode === 1 ? 0.05 : 0.0015)));
    },
    { passive: false },
  );
  canvas.addEventListener('keydown', (e) => {
    const step = 24;
    const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
    if (moves[e.key]) move(e.shiftKey ? 'pan' : 'orbit', ...moves[e.key]);
    else if (e.key === '+' || e.key === '=') move('zoom', 1 / 1.15);
    else if (e.key === '-' || e.key === '_') move('zoom', 1.15);
    else if (e.key === '0') move('frame');
    else return;
    e.preventDefault();
  });
}
