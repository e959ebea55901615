// Shared by the browser test and the measurement script: starts `stem view` on 127.0.0.1 (a free
// port) and Debian's chromium through puppeteer-core, and stops both by PID / handle.
import { spawn } from 'node:child_process';
import puppeteer from 'puppeteer-core';

export const CHROMIUM = process.env.CHROMIUM || '/usr/lib/chromium/chromium';

/// Starts `stem view DIRS --port 0` and resolves with { url, pid, stop() } once it printed its URL.
export function startServer(stemBin, webDir, dirs) {
  return new Promise((resolve, reject) => {
    const child = spawn(stemBin, ['view', ...dirs, '--port', '0', '--web-dir', webDir], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => { child.kill('SIGTERM'); reject(new Error(`stem view printed no URL: ${out}${err}`)); }, 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        const stop = () => new Promise((done) => {
          if (child.exitCode !== null || child.signalCode !== null) return done();
          child.once('exit', () => done());
          process.kill(child.pid, 'SIGTERM');
        });
        resolve({ url: m[0], port: Number(m[1]), pid: child.pid, stop });
      }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`stem view exited (${code}): ${out}${err}`)); });
  });
}

export async function startBrowser() {
  return puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--window-size=1400,1000', '--no-first-run', '--disable-extensions'],
    defaultViewport: { width: 1400, height: 1000 },
  });
}

/// Pixel statistics of a PNG (base64), decoded in the page: fraction of pixels differing from
/// `background` by more than 12 per channel, and the number of distinct colours (4-bit bins).
export async function pixelStats(page, pngBase64, background) {
  return page.evaluate(async (b64, bg) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let differing = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) > 12 || Math.abs(d[i + 1] - bg[1]) > 12 || Math.abs(d[i + 2] - bg[2]) > 12) ++differing;
      colours.add(((d[i] >> 4) << 8) | ((d[i + 1] >> 4) << 4) | (d[i + 2] >> 4));
    }
    return { width: c.width, height: c.height, nonBackground: differing / (d.length / 4), colours: colours.size };
  }, pngBase64, background);
}

/// Scrubbing cost in the page: setTime to `n` pseudo-random times, each followed by a 1-pixel
/// readback of every panel's canvas (forces the GPU work to finish). Returns ms per scrub.
/// `moving`: as while dragging the slider (half-resolution views); else full resolution.
export async function scrubTimes(page, n, moving = true) {
  const times = await page.evaluate((count, movingNow) => {
    const api = window.stemViewer;
    const times = [];
    let seed = 12345;
    const pixel = new Uint8Array(4);
    for (let i = 0; i < count; ++i) {
      seed = (seed * 1103515245 + 12345) % 2147483648;
      const t = (seed / 2147483648) * api.duration;
      const start = performance.now();
      api.setTime(t, movingNow);
      for (const p of api.panels) {
        const gl = p.canvas.getContext('webgl2') || p.canvas.getContext('webgl');
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      }
      times.push(performance.now() - start);
    }
    return times;
  }, n, moving);
  await page.waitForFunction(() => window.stemViewer.sharp);
  return times;
}

export function quantile(values, q) {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * (s.length - 1) + 0.5))];
}
