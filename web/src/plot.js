// Time plot of every episode: explored volume [m^3] (solid, left axis) and the sum of the planner
// nodes' gains (log10, dashed, right axis), with a cursor at the current time. The curves are
// drawn once into an offscreen canvas; moving the cursor only blits it.

export const EPISODE_COLOURS = ['#4cc9f0', '#f8961e'];

export class Plot {
  constructor(canvas, episodes, duration) {
    this.canvas = canvas;
    this.episodes = episodes;
    this.duration = Math.max(duration, 1e-3);
    this.background = document.createElement('canvas');
    this.draw();
  }

  draw() {
    const c = this.canvas;
    const w = (c.width = c.clientWidth || 600), h = (c.height = c.clientHeight || 160);
    const b = this.background;
    b.width = w; b.height = h;
    const g = b.getContext('2d');
    const pad = { l: 48, r: 48, t: 10, b: 22 };
    this.pad = pad;
    g.fillStyle = '#1b1e24'; g.fillRect(0, 0, w, h);
    const vMax = Math.max(1e-6, ...this.episodes.map((e) => Math.max(...e.manifest.explored.map((r) => r[1]), 0)));
    const gains = this.episodes.flatMap((e) => e.iterations.map((it) => Math.log10(Math.max(1, it.gainSum))));
    const gMax = Math.max(1, ...gains);
    const x = (t) => pad.l + (w - pad.l - pad.r) * (t / this.duration);
    const yv = (v) => h - pad.b - (h - pad.t - pad.b) * (v / vMax);
    const yg = (v) => h - pad.b - (h - pad.t - pad.b) * (v / gMax);
    g.strokeStyle = '#444a55'; g.lineWidth = 1;
    g.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
    g.fillStyle = '#aab'; g.font = '11px sans-serif';
    g.fillText(`${vMax.toFixed(0)} m³`, 4, pad.t + 10);
    g.fillText('0', pad.l - 12, h - pad.b);
    g.fillText(`1e${gMax.toFixed(0)}`, w - pad.r + 4, pad.t + 10);
    g.fillText(`${this.duration.toFixed(0)} s`, w - pad.r - 24, h - 6);
    g.fillText('explored (solid) · Σ gain log (dashed)', pad.l + 6, h - 6);
    this.episodes.forEach((e, k) => {
      g.strokeStyle = EPISODE_COLOURS[k % EPISODE_COLOURS.length];
      g.lineWidth = 1.5;
      g.setLineDash([]);
      g.beginPath();
      e.manifest.explored.forEach((r, i) => (i ? g.lineTo(x(r[0]), yv(r[1])) : g.moveTo(x(r[0]), yv(r[1]))));
      g.stroke();
      g.setLineDash([4, 3]);
      g.beginPath();
      e.iterations.forEach((it, i) => {
        const v = Math.log10(Math.max(1, it.gainSum));
        i ? g.lineTo(x(it.t), yg(v)) : g.moveTo(x(it.t), yg(v));
      });
      g.stroke();
    });
    g.setLineDash([]);
    this.x = x;
  }

  setTime(time) {
    const g = this.canvas.getContext('2d');
    g.drawImage(this.background, 0, 0);
    const px = this.x(time);
    g.strokeStyle = '#fff'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(px, this.pad.t); g.lineTo(px, this.canvas.height - this.pad.b); g.stroke();
  }
}
