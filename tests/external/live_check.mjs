// Opens the live preview that `glovebake capture --live` serves in Debian's chromium, headless
// (puppeteer-core, as view_check.mjs), and prints what it saw as JSON; the test
// (tests/viewer/view_test.cpp, ViewPage.LivePreviewFollowsTheCapture) judges it.
//
//   node live_check.mjs URL OUT_DIR
//
// Waits for the page and its first frames; holds the pose (the page's ❚❚ button) for a
// screenshot of the canvas, follows again, waits a second's worth of frames and takes a second
// one (OUT_DIR/live_A.png, live_B.png, each with the hand's screen box). Then a page of another
// origin (a server of this script's own) opens an EventSource to the preview's stream, which
// must be refused. Written to OUT_DIR/result.json and printed: {"console", ready, error, live
// (the page's view.live), "shots": [{frame, png, box}], curves, "cross_origin": {opened,
// state}}.

import { createServer } from 'node:http';
import { writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import puppeteer from 'puppeteer-core';

const [url, out_arg] = process.argv.slice(2);
const out_dir = resolve(out_arg);
const kTimeout = Number(process.env.VIEW_CHECK_TIMEOUT_MS || 120000);

const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  protocolTimeout: kTimeout,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--hide-scrollbars', '--mute-audio'],
});
const result = { console: [], ready: false, error: null, shots: [] };
let other = null;
let page = null;
try {
  page = await browser.newPage();
  page.setDefaultTimeout(kTimeout);
  await page.setViewport({ width: 960, height: 640, deviceScaleFactor: 1 });
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warn') result.console.push(`${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => result.console.push(`pageerror: ${e.message}`));
  await page.goto(url, { waitUntil: 'load', timeout: kTimeout });
  await page.waitForFunction(() => window.glovebakeView && (window.glovebakeView.ready || window.glovebakeView.error),
                             { timeout: kTimeout, polling: 100 });
  Object.assign(result, await page.evaluate(() => ({
    ready: window.glovebakeView.ready, error: window.glovebakeView.error })));
  if (result.ready) {
    const shoot = async (name) => {
      // The button's click, from the page itself (a mouse click waits on the compositor, which
      // a held page does not keep busy); every wait polls on a timer, not on animation frames.
      await page.$eval('#play', (b) => b.click());  // hold
      // Held, and the pose it holds drawn (a held page ignores new frames, so this lasts).
      await page.waitForFunction(() => window.glovebakeView.live.paused &&
                                     window.glovebakeView.renderedFrame === window.glovebakeView.live.frame,
                                 { polling: 50 });
      // The canvas as it is now: the sensor panel under it appears with the first frames.
      const canvas = await page.$eval('#canvas', (c) => {
        const r = c.getBoundingClientRect();
        return { x: r.left, y: r.top, width: r.width, height: r.height };
      });
      const shown = await page.evaluate(() => ({ frame: window.glovebakeView.live.frame,
                                                  box: window.glovebakeView.handBox() }));
      const png = join(out_dir, `${name}.png`);
      await page.screenshot({ path: png, clip: canvas });
      result.shots.push({ frame: shown.frame, png,
                          box: { x: shown.box.x - canvas.x, y: shown.box.y - canvas.y,
                                 width: shown.box.width, height: shown.box.height } });
      await page.$eval('#play', (b) => b.click());  // follow again
      await page.waitForFunction(() => !window.glovebakeView.live.paused, { polling: 50 });
      return shown.frame;
    };
    await page.waitForFunction(() => window.glovebakeView.live && window.glovebakeView.live.received >= 5,
                               { polling: 50 });
    const first = await shoot('live_A');
    await page.waitForFunction((f) => window.glovebakeView.live.frame >= f + 120, { polling: 50 },
                               first);
    await shoot('live_B');
    result.live = await page.evaluate(() => window.glovebakeView.live);
    result.curves = await page.evaluate(() => window.glovebakeView.curves);
    result.summary = await page.$eval('#summary', (s) => s.textContent);
    result.screenshot = join(out_dir, 'live.png');
    await page.screenshot({ path: result.screenshot });

    // Another site's page may not read the stream (the server refuses its Origin).
    other = createServer((request, response) => {
      response.writeHead(200, { 'content-type': 'text/html' }).end('<!doctype html><title>x</title>');
    });
    await new Promise((done) => other.listen(0, '127.0.0.1', done));
    const probe = await browser.newPage();
    await probe.goto(`http://127.0.0.1:${other.address().port}/`);
    result.cross_origin = await probe.evaluate(async (stream) => {
      const source = new EventSource(stream);
      let opened = false;
      source.addEventListener('open', () => { opened = true; });
      source.addEventListener('hello', () => { opened = true; });
      await new Promise((done) => setTimeout(done, 2000));
      const state = source.readyState;
      source.close();
      return { opened, state };
    }, new URL('stream', url).href);
    await probe.close();
  }
} catch (e) {
  result.error = `live_check.mjs: ${e.message} (${e.stack.split('\n').find((l) => l.includes('live_check.mjs:')) || ''})`;
  // Where the page was when it failed.
  result.live = await page?.evaluate(() => window.glovebakeView && window.glovebakeView.live)
      .catch(() => null);
} finally {
  await browser.close();
  if (other) other.close();
}
writeFileSync(join(out_dir, 'result.json'), JSON.stringify(result, null, 1) + '\n');
process.stdout.write(JSON.stringify(result, null, 1) + '\n');
