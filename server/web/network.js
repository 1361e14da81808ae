// The live network: every neuron of the robot's brain as one cell of a grid (560 on the
// Freenove, 1,376 on the Go2), lit when it spikes and fading over about half a second, from
// the frames' spike bits (Frame.spikes: bit i % 8 of byte i / 8, base64 in the JSON), which
// the robot sends only while somebody watches. A raster of cells, not a chart: drawn
// straight on its canvas. Tests read window.flockeNetwork (neurons, frames, last fired).
'use strict';

(function () {
  const F = window.Flocke;
  const FADE_PER_FRAME = 0.8;  // activity left after each frame

  function decode(base64) {
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes;
  }

  // `canvas` is drawn on; `note` (the "not yet streamed" text) is hidden at the first spikes;
  // `neurons` is the brain's count when known (else the bits' count).
  F.networkView = function (canvas, note, neurons) {
    const state = {neurons: neurons || 0, frames: 0, lastFired: 0, lastSequence: null, lastSpikes: null};
    window.flockeNetwork = state;
    let activity = null;
    let pending = false;

    function draw() {
      pending = false;
      const n = state.neurons;
      if (!activity || !n) return;
      const box = canvas.parentNode.getBoundingClientRect();
      const dpr = window.devicePixelRatio || 1;
      canvas.width = Math.max(1, Math.round(box.width * dpr));
      canvas.height = Math.max(1, Math.round(box.height * dpr));
      const ctx = canvas.getContext('2d');
      // The squarest grid of the box's shape that holds every neuron.
      const cols = Math.ceil(Math.sqrt(n * canvas.width / canvas.height));
      const rows = Math.ceil(n / cols);
      const w = canvas.width / cols, h = canvas.height / rows;
      ctx.fillStyle = '#0f172a';
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      for (let i = 0; i < n; i++) {
        const a = activity[i];
        if (a < 0.02) continue;
        ctx.fillStyle = `rgba(250, 204, 21, ${Math.min(1, a).toFixed(3)})`;
        ctx.fillRect((i % cols) * w + 0.5, Math.floor(i / cols) * h + 0.5, Math.max(1, w - 1), Math.max(1, h - 1));
      }
    }

    return {
      // A frame of the live stream; one without spikes (nobody watched yet) is passed over.
      push(frame) {
        const spikes = frame.spikes;
        if (!spikes) return;
        const bits = decode(spikes);
        if (!state.neurons || state.neurons > bits.length * 8) state.neurons = bits.length * 8;
        if (!activity || activity.length !== state.neurons) activity = new Float32Array(state.neurons);
        let fired = 0;
        for (let i = 0; i < state.neurons; i++) {
          const on = (bits[i >> 3] >> (i & 7)) & 1;
          activity[i] = on ? 1 : activity[i] * FADE_PER_FRAME;
          fired += on;
        }
        state.frames++;
        state.lastFired = fired;
        state.lastSequence = frame.sequence;
        state.lastSpikes = spikes;
        if (note) note.hidden = true;
        if (!pending) {
          pending = true;
          requestAnimationFrame(draw);
        }
      },
    };
  };
})();
