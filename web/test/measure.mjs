// Load and scrubbing times of the viewer for recorded episodes (docs/viewer.md):
//   node web/test/measure.mjs build/dev/apps/stem/stem build/dev/web DIR [DIR2]
// Prints JSON: load time (navigation start to the page being ready, median of 5 loads), the
// record size, scrub times (setTime + render + readback) and animation frame intervals while
// playing.
import { startServer, startBrowser, scrubTimes, quantile } from './harness.mjs';

const [stemBin, webDir, ...dirs] = process.argv.slice(2);
if (!stemBin || !webDir || dirs.length === 0) {
  console.error('usage: node measure.mjs STEM_BIN WEB_DIR DIR [DIR2]');
  process.exit(2);
}
const server = await startServer(stemBin, webDir, dirs);
const browser = await startBrowser();
try {
  const loads = [];
  let page;
  for (let i = 0; i < 5; ++i) {
    if (page) await page.close();
    page = await browser.newPage();
    await page.goto(server.url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.stemViewer.ready || window.stemViewer.error, { timeout: 60000 });
    const r = await page.evaluate(() => ({ error: window.stemViewer.error, readyAt: window.stemViewer.readyAt, loadMs: window.stemViewer.loadMs,
      breakdown: window.stemViewer.loadBreakdownMs, panels: window.stemViewer.panels.map((p) => p.timing) }));
    if (r.error) throw new Error(r.error);
    loads.push(r);
  }
  const info = await page.evaluate(() => window.stemViewer.panels.map((p) => ({ name: p.name, iterations: p.iterations, bytes: p.bytes, occupied: p.occupiedSegments, frontier: p.frontierSegments })));
  const scrub = await scrubTimes(page, 60, true);
  const sharp = await scrubTimes(page, 20, false);
  const frames = await page.evaluate(async () => {
    const api = window.stemViewer;
    api.setTime(0);
    document.getElementById('play').click();
    const stamps = [];
    await new Promise((done) => {
      const tick = (now) => { stamps.push(now); if (stamps.length < 90) requestAnimationFrame(tick); else done(); };
      requestAnimationFrame(tick);
    });
    document.getElementById('play').click();
    return stamps.slice(1).map((t, i) => t - stamps[i]);
  });
  if (process.env.SCREENSHOT) {
    // A picture for the docs: the given fraction of the episode (default 0.6), 1100 x 820.
    if (await page.evaluate(() => window.stemViewer.playing)) await page.click('#play');
    await page.setViewport({ width: 1100, height: 820 });
    await page.evaluate((f) => { window.dispatchEvent(new Event('resize')); window.stemViewer.setTime(f * window.stemViewer.duration); },
      Number(process.env.SCREENSHOT_AT || 0.6));
    await page.screenshot({ path: process.env.SCREENSHOT });
  }
  console.log(JSON.stringify({
    episodes: info,
    load_ms: { median_to_ready: quantile(loads.map((l) => l.readyAt), 0.5), median_parse_and_build: quantile(loads.map((l) => l.loadMs), 0.5), all_to_ready: loads.map((l) => Math.round(l.readyAt)), breakdowns: loads.map((l) => ({ ...l.breakdown, panels: l.panels })) },
    scrub_ms: { median: quantile(scrub, 0.5), p95: quantile(scrub, 0.95), max: Math.max(...scrub) },
    full_resolution_update_ms: { median: quantile(sharp, 0.5), p95: quantile(sharp, 0.95) },
    play_frame_interval_ms: { median: quantile(frames, 0.5), p95: quantile(frames, 0.95) },
  }, null, 2));
} finally {
  await browser.close();
  await server.stop();
}
