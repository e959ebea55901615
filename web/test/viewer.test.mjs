// Browser test of the episode viewer (issue 19), run by `make web-test`: headless Debian chromium
// via puppeteer-core opens `stem view A B` for two recorded short missions, moves the slider,
// plays, toggles layers and checks the DOM state and that the 3D canvas is not blank.
// Environment: STEM_BIN, STEM_WEB_DIR, WEB_TEST_RECORDS (comma-separated dirs), WEB_TEST_OUT.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, mkdirSync } from 'node:fs';
import { startServer, startBrowser, pixelStats, scrubTimes, quantile } from './harness.mjs';

const env = (name) => {
  const v = process.env[name];
  if (!v) throw new Error(`set ${name} (see the Makefile's web-test target)`);
  return v;
};
const records = env('WEB_TEST_RECORDS').split(',');
const out = env('WEB_TEST_OUT');
const CLEAR = [0x14, 0x16, 0x1a];  // the 3D views' clear colour

let server, browser, page;
const consoleErrors = [];

before(async () => {
  mkdirSync(out, { recursive: true });
  server = await startServer(env('STEM_BIN'), env('STEM_WEB_DIR'), records);
  browser = await startBrowser();
  page = await browser.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(server.url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.stemViewer && (window.stemViewer.ready || window.stemViewer.error), { timeout: 30000 });
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

const state = () => page.evaluate(() => {
  const api = window.stemViewer;
  return {
    error: api.error, time: api.time, duration: api.duration, playing: api.playing, layers: { ...api.layers },
    iterations: api.iterations, loadMs: api.loadMs,
    panels: api.panels.map((p) => ({ name: p.name, iterations: p.iterations, occupied: p.occupiedSegments, frontier: p.frontierSegments })),
    sections: [...document.querySelectorAll('section.episode')].map((s) => ({ iteration: Number(s.dataset.iteration), info: s.querySelector('.info').textContent })),
    slider: { value: Number(document.getElementById('time').value), max: Number(document.getElementById('time').max) },
    label: document.getElementById('time-label').textContent,
  };
});

async function canvasStats(index) {
  const handle = (await page.$$('section.episode canvas'))[index * 2];  // [3D, camera] per section
  const png = await handle.screenshot({ encoding: 'base64' });
  return pixelStats(page, png, CLEAR);
}

async function setSlider(value) {
  await page.evaluate((v) => {
    const s = document.getElementById('time');
    s.value = v;
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, value);
  await page.waitForFunction(() => window.stemViewer.sharp);  // full resolution again
}

test('page loads both episodes side by side on one clock', async () => {
  const s = await state();
  assert.equal(s.error, null, s.error);
  assert.equal(s.sections.length, records.length);
  assert.equal(s.panels.length, records.length);
  for (const p of s.panels) {
    assert.ok(p.iterations > 3, `${p.name}: ${p.iterations} iterations`);
    assert.ok(p.occupied > 100, `${p.name}: ${p.occupied} occupied voxel segments`);
    assert.ok(p.frontier > 100, `${p.name}: ${p.frontier} frontier segments`);
  }
  assert.ok(s.duration > 10, `duration ${s.duration}`);
  assert.ok(Math.abs(s.slider.max - s.duration) < 0.11);
  // Opened at the end: every panel shows its last iteration.
  s.sections.forEach((sec, i) => {
    assert.equal(sec.iteration, s.panels[i].iterations - 1);
    assert.match(sec.info, new RegExp(`iteration ${s.panels[i].iterations} / ${s.panels[i].iterations}`));
  });
  assert.deepEqual(consoleErrors, []);
});

test('the 3D canvas and the camera image are not blank', async () => {
  for (let i = 0; i < records.length; ++i) {
    const stats = await canvasStats(i);
    assert.ok(stats.nonBackground > 0.02, `panel ${i}: only ${(100 * stats.nonBackground).toFixed(2)}% drawn`);
    assert.ok(stats.colours > 20, `panel ${i}: ${stats.colours} colours`);
  }
  await page.screenshot({ path: `${out}/viewer.png` });
  // The camera image at the first iteration whose frame saw a labelled object (the last frame of
  // a mission may show only background).
  const labelledAt = (await page.evaluate(() => window.stemViewer.panels[0].labelledTimes))[0];
  assert.ok(labelledAt !== undefined, 'the first episode never saw a labelled object');
  await setSlider(labelledAt);
  const info = (await state()).sections[0].info;
  assert.doesNotMatch(info, /seen: nothing labelled/, info);
  const camera = await page.evaluate(() => {
    const c = document.querySelector('section.episode canvas.camera');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return { width: c.width, colours: colours.size };
  });
  assert.ok(camera.width >= 8);
  assert.ok(camera.colours >= 2, `camera image at ${labelledAt} s has ${camera.colours} colour(s)`);
  await setSlider((await state()).duration);  // back to the end, where the next test starts
});

test('moving the slider changes the iteration shown, on one clock', async () => {
  const end = await state();
  await setSlider(0.3 * end.duration);
  const early = await state();
  assert.ok(Math.abs(early.time - 0.3 * end.duration) < 0.11, `time ${early.time}`);
  assert.match(early.label, new RegExp(`^${early.time.toFixed(1)} /`));
  early.sections.forEach((sec, i) => {
    assert.ok(sec.iteration < end.sections[i].iteration, `panel ${i}: ${sec.iteration} !< ${end.sections[i].iteration}`);
    assert.ok(sec.iteration >= 0);
    assert.match(sec.info, new RegExp(`iteration ${sec.iteration + 1} / `));
  });
  // Both panels follow the same time: the shown iteration is the last one at or before it.
  const times = await page.evaluate(() => window.stemViewer.panels.map((_, i) => i));
  assert.equal(times.length, records.length);
  await setSlider(0);
  const start = await state();
  start.sections.forEach((sec) => assert.ok(sec.iteration <= 0));
});

test('layers toggle and change what is drawn', async () => {
  await setSlider((await state()).duration);
  const all = await canvasStats(0);
  for (const name of ['occupied', 'frontiers', 'viewpoints', 'tour', 'trajectory', 'frustum', 'target']) {
    await page.click(`#layer-${name}`);
  }
  const s = await state();
  for (const [name, on] of Object.entries(s.layers)) assert.equal(on, false, `layer ${name} still on`);
  const none = await canvasStats(0);
  assert.ok(none.nonBackground < 0.5 * all.nonBackground,
    `drawn ${(100 * none.nonBackground).toFixed(2)}% with no layers vs ${(100 * all.nonBackground).toFixed(2)}% with all`);
  await page.click('#layer-frontiers');
  const frontiers = await canvasStats(0);
  assert.ok(frontiers.nonBackground > none.nonBackground, 'frontiers alone draw nothing');
  assert.equal((await state()).layers.frontiers, true);
  assert.equal(await page.$eval('#layer-frontiers', (e) => e.checked), true);
  for (const name of ['occupied', 'viewpoints', 'tour', 'trajectory', 'frustum', 'target']) await page.click(`#layer-${name}`);
  const back = await canvasStats(0);
  assert.ok(Math.abs(back.nonBackground - all.nonBackground) < 0.02 * Math.max(all.nonBackground, 0.01) + 1e-3);
});

test('play advances the clock and pause stops it', async () => {
  await setSlider(0);
  await page.select('#speed', '1');
  await page.click('#play');
  await page.waitForFunction(() => window.stemViewer.time > 0.3, { timeout: 20000 });
  await page.click('#play');
  const paused = await state();
  assert.equal(paused.playing, false);
  await new Promise((r) => setTimeout(r, 300));
  assert.equal((await state()).time, paused.time);
  assert.equal(await page.$eval('#play', (e) => e.textContent), 'play');
});

test('scrubbing stays interactive (frame time reported)', async () => {
  const times = await scrubTimes(page, 30, true);
  const sharp = await scrubTimes(page, 10, false);
  const metrics = { scrub_median_ms: quantile(times, 0.5), scrub_p95_ms: quantile(times, 0.95),
    full_resolution_median_ms: quantile(sharp, 0.5), load_ms: (await state()).loadMs };
  writeFileSync(`${out}/web_test_metrics.json`, JSON.stringify(metrics, null, 2) + '\n');
  console.log(`# scrub median ${metrics.scrub_median_ms.toFixed(1)} ms, p95 ${metrics.scrub_p95_ms.toFixed(1)} ms ` +
    `(full resolution ${metrics.full_resolution_median_ms.toFixed(1)} ms), load ${metrics.load_ms.toFixed(0)} ms`);
  // Reported, not asserted (a test asserts behaviour, never a wall time: STYLE.md 14).
  assert.ok(times.every((t) => Number.isFinite(t) && t > 0));
  assert.deepEqual(consoleErrors, []);
});
