// Camera controls: pointer, wheel and key events on a canvas, turned into the
// viewer's camera moves. The viewer itself may live in the render worker,
// which sees no DOM events, so the moves are handed to `move(op, ...args)`
// with op one of 'orbit' (dx, dy), 'pan' (dx, dy), 'zoom' (factor), 'frame'.
//
// Drag orbits (a flat viewer pans); right/middle drag or Shift+drag pans, as
// do two fingers; the wheel and a pinch zoom. Keyboard on the focused
// canvas: arrows orbit, Shift+arrows pan, +/− zoom, 0 resets the view.

/**
 * @param {HTMLCanvasElement} canvas
 * @param {(op: 'orbit' | 'pan' | 'zoom' | 'frame', ...args: number[]) => void} move
 */
export function listen(canvas, move) {
  const pointers = new Map();
  let pinch = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey });
    pinch = null;
  });
  const up = (e) => {
    pointers.delete(e.pointerId);
    pinch = null;
  };
  canvas.addEventListener('pointerup', up);
  canvas.addEventListener('pointercancel', up);
  canvas.addEventListener('pointermove', (e) => {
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
