// Opens a page `glovebake view` wrote in Debian's chromium, headless, over the DevTools
// protocol (puppeteer-core), works its controls and prints what it saw as JSON; the test
// (tests/viewer/view_test.cpp) compares that with the .glb.
//
//   node view_check.mjs PAGE.html OUT_DIR [--frames A,B] [--pick FILE.glb] [--serve]
//
// --frames A,B  moves take 0's slider to frame A, then B; screenshots of the canvas at each go
//               to OUT_DIR/frame_A.png and OUT_DIR/frame_B.png, with the hand's screen box at
//               each (canvas pixels)
// --pick FILE   a page that reads its .glb from beside it: give it FILE through its file
//               picker (a page opened from disk cannot read it by itself)
// --serve       open the page over http from 127.0.0.1 (a local server of PAGE's folder)
//               instead of file:, so it fetches its .glb itself
//
// Written to OUT_DIR/result.json and printed: {"console": [errors and warnings], "blocked":
// [requests to anywhere else], ready, error, "takes": [{name, summary, frames, duration,
// last_frame}], "canvas", "shots": [{frame, png, label, box, curves: the sensor panel's lanes
// and cursor, or null}], "cameras": [picker entries],
// "camera_shots": [{camera, png, box}] (each of the file's cameras, camera_N.png), "hover",
// "tooltip", "screenshot"}. Chromium's WebGL runs on SwiftShader (no GPU): ANGLE's SwiftShader
// backend, which Chromium only uses without a GPU when told it may (--enable-unsafe-swiftshader).

import { createServer } from 'node:http';
import { createReadStream, statSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import puppeteer from 'puppeteer-core';

const args = process.argv.slice(2);
const option = (name) => {
  const i = args.indexOf(name);
  return i < 0 ? null : args[i + 1];
};
const page_path = resolve(args[0]);
const out_dir = resolve(args[1]);
const frames = (option('--frames') || '').split(',').filter((s) => s !== '').map(Number);
const pick = option('--pick');
const serve = args.includes('--serve');
// Long enough for a one-hour take (~200 MB to parse), short of ctest's 600 s, so a wait that
// never ends is reported with where it was.
const kTimeout = Number(process.env.VIEW_CHECK_TIMEOUT_MS || 300000);

let server = null;
let url = pathToFileURL(page_path).href;
if (serve) {
  const root = dirname(page_path);
  server = createServer((request, response) => {
    const file = join(root, decodeURIComponent(new URL(request.url, 'http://x').pathname));
    try {
      if (!file.startsWith(root) || !statSync(file).isFile()) throw new Error('no');
      response.writeHead(200, { 'content-length': statSync(file).size });
      createReadStream(file).pipe(response);
    } catch {
      response.writeHead(404).end();
    }
  });
  await new Promise((done) => server.listen(0, '127.0.0.1', done));
  url = `http://127.0.0.1:${server.address().port}/${encodeURIComponent(basename(page_path))}`;
}
const origin = serve ? new URL(url).origin : null;

const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  protocolTimeout: kTimeout,
  args: ['--no-sandbox',  // CI runs as root
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--hide-scrollbars', '--mute-audio'],
});
const result = { console: [], blocked: [], ready: false, error: null, takes: [], shots: [] };
try {
  const page = await browser.newPage();
  page.setDefaultTimeout(kTimeout);
  await page.setViewport({ width: 960, height: 640, deviceScaleFactor: 1 });
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warn') result.console.push(`${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => result.console.push(`pageerror: ${e.message}`));
  // Nothing but the page, its data: URLs and (served) its own folder.
  await page.setRequestInterception(true);
  page.on('request', (request) => {
    const u = request.url();
    const own = u.startsWith('data:') || u.startsWith('blob:') ||
                (serve ? u.startsWith(origin + '/') : u === url);
    if (own) {
      request.continue();
    } else {
      result.blocked.push(u);
      request.abort();
    }
  });

  await page.goto(url, { waitUntil: 'load', timeout: kTimeout });
  if (pick) {
    await page.waitForSelector('#pick:not([hidden])');
    const input = await page.$('#pick-file');
    await input.uploadFile(resolve(pick));
  }
  await page.waitForFunction(() => window.glovebakeView && (window.glovebakeView.ready || window.glovebakeView.error),
                             { timeout: kTimeout, polling: 200 });
  Object.assign(result, await page.evaluate(() => ({
    ready: window.glovebakeView.ready, error: window.glovebakeView.error })));
  if (result.ready) {
    // The take picker: every option, and what the page shows for each.
    const options = await page.$$eval('#take option', (os) => os.map((o) => o.value));
    for (const value of options) {
      await page.select('#take', value);
      result.takes.push(await page.evaluate(() => {
        const s = document.getElementById('summary');
        return { name: document.querySelector('#take option:checked').textContent,
                 summary: s.textContent, frames: Number(s.dataset.frames),
                 duration: Number(s.dataset.duration),
                 last_frame: document.getElementById('slider').max };
      }));
    }
    if (options.length) await page.select('#take', options[0]);
    const canvas = await page.$eval('#canvas', (c) => {
      const r = c.getBoundingClientRect();
      return { x: r.left, y: r.top, width: r.width, height: r.height };
    });
    result.canvas = canvas;
    for (const frame of frames) {
      // The slider as a user moves it: its value, then its input event.
      // Then an image drawn after it.
      const before = await page.$eval('#slider', (s, f) => {
        const renders = window.glovebakeView.renders;
        s.value = String(f);
        s.dispatchEvent(new Event('input', { bubbles: true }));
        return renders;
      }, frame);
      await page.waitForFunction((f, n) => window.glovebakeView.renderedFrame === f &&
                                           window.glovebakeView.renders > n, {}, frame, before);
      const shown = await page.evaluate(() => ({
        label: document.getElementById('frame').textContent,
        box: window.glovebakeView.handBox(), curves: window.glovebakeView.curves }));
      const png = join(out_dir, `frame_${frame}.png`);
      await page.screenshot({ path: png, clip: canvas });
      result.shots.push({ frame, png, label: shown.label, curves: shown.curves,
                          box: { x: shown.box.x - canvas.x, y: shown.box.y - canvas.y,
                                 width: shown.box.width, height: shown.box.height } });
    }
    // The camera picker: orbit, then the file's cameras; each file camera shown once.
    result.cameras = await page.$$eval('#camera option', (os) => os.map((o) => o.textContent));
    result.camera_shots = [];
    const camera_values = await page.$$eval('#camera option', (os) => os.map((o) => o.value));
    for (const value of camera_values.filter((v) => v !== 'orbit')) {
      const before = await page.$eval('#camera', (select, v) => {
        const renders = window.glovebakeView.renders;
        select.value = v;
        select.dispatchEvent(new Event('change', { bubbles: true }));
        return renders;
      }, value);
      await page.waitForFunction((n) => window.glovebakeView.renders > n, {}, before);
      const box = await page.evaluate(() => window.glovebakeView.handBox());
      const png = join(out_dir, `camera_${value}.png`);
      await page.screenshot({ path: png, clip: canvas });
      result.camera_shots.push({ camera: value, png,
                                 box: { x: box.x - canvas.x, y: box.y - canvas.y,
                                        width: box.width, height: box.height } });
    }
    if (camera_values.length > 1) await page.select('#camera', 'orbit');
    // Hover: the pointer on the hand's middle names the segment under it.
    const box = await page.evaluate(() => window.glovebakeView.handBox());
    let hover = '';
    for (const [fx, fy] of [[0.5, 0.5], [0.5, 0.3], [0.5, 0.7], [0.3, 0.5], [0.7, 0.5]]) {
      await page.mouse.move(box.x + box.width * fx, box.y + box.height * fy);
      hover = await page.evaluate(() => window.glovebakeView.hover);
      if (hover) break;
    }
    result.hover = hover;
    result.tooltip = await page.$eval('#tooltip', (t) => (t.hidden ? '' : t.textContent));
    await page.mouse.move(1, 1);
    await page.waitForFunction(() => document.getElementById('tooltip').hidden);
    result.screenshot = join(out_dir, 'viewer.png');
    await page.screenshot({ path: result.screenshot });
  }
} catch (e) {
  result.error = `view_check.mjs: ${e.message} (${e.stack.split('\n').find((l) => l.includes('view_check.mjs:')) || ''})`;
} finally {
  await browser.close();
  if (server) server.close();
}
writeFileSync(join(out_dir, 'result.json'), JSON.stringify(result, null, 1) + '\n');
process.stdout.write(JSON.stringify(result, null, 1) + '\n');
