// The render worker: runs the Renderer (renderer.js, which lists the
// messages) on the page's two canvases, handed over as OffscreenCanvases in
// the first message, { type: 'canvases', canvases: { view, view2d } }.

import { Renderer } from './renderer.js';

let renderer = null;

self.onmessage = ({ data }) => {
  if (data.type === 'canvases') renderer = new Renderer(data.canvases, (message) => self.postMessage(message));
  else renderer?.handle(data);
};
