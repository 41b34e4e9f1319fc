// shaketable-web in a real browser (Debian's Chromium, headless, driven by playwright-core)
// against shaketabled on the simulated rig in virtual time. Screenshots go to $SHAKE_WEB_OUT.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import path from 'node:path';
import * as h from './harness.mjs';

let daemon;
let konsole;
let chrome;
let ref;

before(async () => {
  daemon = await h.startDaemon();
  ref = h.reference(daemon.dir);
  h.shakectl(daemon.socket, 'hydraulics', 'on');
  konsole = await h.startConsole(daemon.socket);
  chrome = await h.browser();
});

after(async () => {
  await chrome?.close();
  konsole?.proc.kill('SIGTERM');
  daemon?.proc.kill('SIGTERM');
});

const status = () => h.request(daemon.socket, { cmd: 'status' });
const ACHIEVED = [0x33, 0x99, 0xff];  // the achieved trace's colour (console.js)
const REFERENCE = [0x11, 0x11, 0x11];

async function startCampaign(page, name, iterations, frf = '') {
  await page.fill('#c-reference', ref);
  await page.fill('#c-frf', frf);
  await page.fill('#c-iterations', String(iterations));
  await page.selectOption('#c-method', 'adaptive');
  await page.fill('#c-out', path.join(daemon.data, name));
  await page.click('#campaign-form button[type=submit]');
  await h.until('the campaign to run', async () => (await status()).job === 'campaign', { timeout: 20000 });
}

/// The last campaign's drive, played `times` from the page's button (one run each).
async function play(page, times) {
  for (let i = 0; i < times; ++i) {
    const before = (await status()).last_job;
    await page.click('button[data-cmd*="play"]');
    await h.until('the play to end', async () => {
      const st = await status();
      return st.job === null && JSON.stringify(st.last_job) !== JSON.stringify(before);
    }, { timeout: 60000 });
  }
}

test('the operator page loads with no console error, draws real samples and shows the campaign', async () => {
  const page = await h.openPage(chrome, konsole.url);
  const first = await h.shown(page);
  assert.equal(first.role, 'operator');
  assert.equal(first.motion, true, 'the daemon lets this user move the table');
  assert.equal(await page.isVisible('#motion-panel'), true);
  assert.equal(page.url(), konsole.base + '/', 'the token is gone from the address');

  await startCampaign(page, 'web1', 2);
  // A control run: both traces drawn, the reference over the achieved.
  await h.until('a control run on the scopes', async () => {
    const st = await status();
    return st.ok && st.run && (await page.evaluate(() => {
      const s = window.shaketableConsole.scopes.channels;
      return s && s.min[0].some((v) => v !== null);
    }));
  }, { timeout: 60000 });
  await h.sleep(600);  // a few frames and a redraw
  const blue = await h.tracePixels(page, '#channel-scopes canvas', ACHIEVED);
  const dark = await h.tracePixels(page, '#channel-scopes canvas', REFERENCE);
  assert.ok(blue.slice(0, 6).every((n) => n > 100), `achieved traces drawn: ${blue}`);
  assert.ok(dark.slice(0, 6).every((n) => n > 20), `reference traces drawn: ${dark}`);
  await page.screenshot({ path: path.join(h.out, 'console-campaign-running.png'), fullPage: true });
  await page.screenshot({ path: path.join(h.out, 'console.png') });  // the README's picture

  // What the page shows is what the daemon says.
  const st = await status();
  const header = await page.evaluate(() => ({
    state: document.getElementById('state').textContent,
    hydraulics: document.getElementById('hydraulics').textContent,
    supply: parseFloat(document.getElementById('supply').textContent),
    rig: document.getElementById('rig').textContent,
  }));
  assert.equal(header.rig, st.rig);
  assert.equal(header.hydraulics, st.hydraulics);
  assert.ok(Math.abs(header.supply - st.supply_pressure_mpa) < 0.5, `${header.supply} against ${st.supply_pressure_mpa}`);
  const [supplyLo, supplyHi] = JSON.parse(await page.getAttribute('#channel-scopes .scope:last-child .values', 'data-last'))[0];
  assert.ok(Math.abs(supplyLo - st.supply_pressure_mpa) < 0.5 && Math.abs(supplyHi - st.supply_pressure_mpa) < 0.5,
    `the supply scope ${supplyLo}..${supplyHi} MPa against the status' ${st.supply_pressure_mpa}`);
  assert.match(await page.textContent('#lost'), /samples lost by the daemon's stream/);

  // The campaign's iterations as they come, then its report from the page.
  await h.until('the campaign to end', async () => (await status()).job === null, { timeout: 120000 });
  await h.until('the page to show 3 iterations', async () => (await h.shown(page)).iterations === 3);
  assert.match(await page.textContent('#runs-to'), /table runs to 10 \/ 5 \/ 3 %: \d+/);
  const rows = await page.$$eval('#iterations tbody tr', (trs) => trs.length);
  assert.equal(rows, 3);
  await h.until('web1 among the past campaigns', async () =>
    (await page.$$eval('#campaigns tbody tr td:first-child', (tds) => tds.map((t) => t.textContent))).includes('web1'));
  await page.screenshot({ path: path.join(h.out, 'console-campaign-done.png'), fullPage: true });
  const [report] = await Promise.all([page.context().waitForEvent('page'), page.click('#report-link a')]);
  await report.waitForLoadState('load', { timeout: 120000 });
  assert.match(await report.title(), /web1|campaign/i);
  await h.until('the report figures', () => report.evaluate(() => document.body.dataset.figures !== undefined), { timeout: 120000 });
  await report.screenshot({ path: path.join(h.out, 'report-from-console.png') });
  assert.deepEqual(page.errors, [], 'no console error on the page');
});

test('Stop during a campaign brings the rig to rest and the page shows it', async () => {
  const page = await h.openPage(chrome, konsole.url);
  await startCampaign(page, 'web-stopped', 5);
  await h.until('a run playing', async () => (await status()).run, { timeout: 30000 });
  await page.click('#stop');
  await h.until('the campaign to end', async () => (await status()).job === null, { timeout: 60000 });
  const st = await status();
  assert.equal(st.servo_mode, 'hold');
  assert.equal(st.state, 'armed');
  await h.until('the page to show the table at rest', async () => {
    const s = await h.shown(page);
    return s.status.state === 'armed' && s.status.job === null &&
      (await page.textContent('#state')) === 'armed' && (await page.textContent('#job')) === 'none';
  });
  const job = await page.evaluate(() => window.shaketableConsole.lastJob);
  assert.equal(job.reply.result, 'aborted', JSON.stringify(job));
  assert.match(await page.textContent('#last-job'), /campaign ended: aborted/);
  assert.deepEqual(page.errors, []);
});

test('a viewer sees no motion controls, can stop, and a forged motion request is refused', async () => {
  const viewer = await h.openPage(chrome, konsole.base + '/');
  const v = await h.shown(viewer);
  assert.equal(v.role, 'viewer');
  assert.equal(await viewer.isVisible('#motion-panel'), false);
  assert.equal(await viewer.isVisible('#stop'), true);
  assert.equal(await viewer.isVisible('#abort'), true);
  await viewer.screenshot({ path: path.join(h.out, 'console-viewer.png'), fullPage: true });

  const before = await status();
  // The page's own request with its CSRF token: refused, the viewer has not the token.
  const forged = await viewer.evaluate(() => window.shaketableCommand({ cmd: 'hydraulics', state: 'off' }));
  assert.equal(forged.status, 403);
  assert.match(forged.reply.error, /token/);
  // Without the CSRF token, and from no browser at all.
  const noCsrf = await viewer.evaluate(async () => (await fetch('/api/command', {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{"cmd":"stop"}' })).status);
  assert.equal(noCsrf, 403);
  const bare = await fetch(konsole.base + '/api/command', { method: 'POST',
    headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ cmd: 'hydraulics', state: 'off' }) });
  assert.equal(bare.status, 401);
  // A wrong token logs nobody in.
  const wrong = await fetch(konsole.base + '/?token=' + 'f'.repeat(48), { redirect: 'manual' });
  assert.equal(wrong.status, 403);
  const after = await status();
  assert.equal(after.hydraulics, before.hydraulics, 'nothing changed');
  assert.equal(after.state, before.state);

  // Stop is for anyone.
  const stop = await viewer.evaluate(() => window.shaketableCommand({ cmd: 'stop' }));
  assert.equal(stop.status, 200);
  assert.equal(stop.reply.ok, true);
  // The two refusals above are the page's only errors (Chromium logs a 403 as one).
  assert.equal(viewer.errors.length, 2, viewer.errors.join('\n'));
  assert.ok(viewer.errors.every((e) => /status of 403/.test(e)), viewer.errors.join('\n'));
  assert.match(konsole.log(), /POST \/api\/command 403 viewer [0-9a-f]{8}: 'hydraulics' needs an operator/);
});

function upgrade(headers) {
  return new Promise((resolve) => {
    const req = http.request({ host: '127.0.0.1', port: konsole.port, path: '/ws', headers: {
      Connection: 'Upgrade', Upgrade: 'websocket', 'Sec-WebSocket-Version': '13',
      'Sec-WebSocket-Key': 'dGhlIHNhbXBsZSBub25jZQ==', ...headers } });
    req.on('upgrade', (res, socket) => { socket.destroy(); resolve(res.statusCode); });
    req.on('response', (res) => { res.resume(); resolve(res.statusCode); });
    req.end();
  });
}

async function viewerCookie() {
  const res = await fetch(konsole.base + '/');
  return res.headers.get('set-cookie').split(';')[0];
}

test('a WebSocket from a foreign Origin, or a foreign Host, is refused', async () => {
  const cookie = await viewerCookie();
  assert.match(cookie, /^shaketable_session=[0-9a-f]{32}$/);
  assert.equal(await upgrade({ Cookie: cookie, Origin: 'http://evil.example' }), 403);
  assert.equal(await upgrade({ Cookie: cookie }), 403, 'no Origin: no browser page of ours');
  assert.equal(await upgrade({ Origin: konsole.base }), 401, 'no session');
  assert.equal(await upgrade({ Cookie: cookie, Origin: konsole.base }), 101, 'the page itself');
  const rebound = await new Promise((resolve) => {
    http.get({ host: '127.0.0.1', port: konsole.port, path: '/', headers: { Host: `evil.example:${konsole.port}` } },
      (res) => { res.resume(); resolve(res.statusCode); });
  });
  assert.equal(rebound, 421);
  const cors = await fetch(konsole.base + '/api/status', { method: 'OPTIONS', headers: { Origin: 'http://evil.example' } });
  assert.equal(cors.headers.get('access-control-allow-origin'), null);
  assert.match(konsole.log(), /WebSocket from a foreign Origin http:\/\/evil\.example/);
});

test('a tab that stops reading does not grow the console\'s memory', async () => {
  const cookie = await viewerCookie();
  // A WebSocket that asks for every scope, then never reads a byte: the kernel's buffers fill,
  // then the console's queue for it, which must stop at its bound and drop scope frames.
  const stalled = await h.rawSocket(konsole, cookie);
  await h.sleep(200);
  stalled.write(h.maskedFrame(1, '{"actuators":true}'));
  stalled.pause();
  // Beside it, a reader of the same feed: what the stalled one would have queued.
  const reader = await h.feedReader(konsole, cookie);
  reader.send('{"actuators":true}');

  const page = await h.openPage(chrome, konsole.url);
  const rss0 = h.rssKiB(konsole.proc.pid);
  let peak = rss0;
  const sampling = setInterval(() => { peak = Math.max(peak, h.rssKiB(konsole.proc.pid)); }, 50);
  // First the campaign's runs (with web1's FRF: no identification) of the actuators' 48
  // signals: the stalled tab's queue fills to its bound.
  await startCampaign(page, 'web-stalled', 5, path.join(daemon.data, 'web1', 'frf.csv'));
  await h.until('the campaign to end', async () => (await status()).job === null, { timeout: 120000 });
  const peak1 = peak;
  const fed1 = reader.bytes;
  // Then as much feed again: a console that kept what the stalled tab does not read would grow
  // by about that much more; a bounded one stays where it was, however slow the machine (on a
  // slow one the reading page's and the reader's queues fill too, in the first part).
  for (let i = 0; i < 8 && reader.bytes - fed1 < fed1; ++i) await play(page, 1);
  clearInterval(sampling);
  const fed2 = reader.bytes - fed1;
  const stats = await (await fetch(konsole.base + '/api/stats', { headers: { Cookie: cookie } })).json();
  const stalledStats = stats.pages.reduce((a, b) => (b.queued_bytes > a.queued_bytes ? b : a));
  const frames = (await h.shown(page)).frames;
  console.log(`console RSS ${rss0} kB before, ${peak1} kB at most in the campaign, ${peak} kB ` +
    `after ${fed2} more bytes of feed; the stalled tab: ${stalledStats.queued_bytes} bytes queued, ` +
    `${stalledStats.dropped_frames} frames dropped; a reader of the same feed got ${fed1} + ${fed2} ` +
    `bytes; the reading page ${frames} frames`);
  // The console's socket buffer (2 x 256 KiB), the stalled reader's (at most 6 MB, Linux's
  // tcp_rmem; 128 KiB while it reads nothing) and the 1 MiB queue hold less than this.
  assert.ok(fed1 > 3e6, `${fed1} bytes: more than the buffers and the queue hold`);
  assert.ok(fed2 > 3e6, `${fed2} bytes more`);
  assert.ok(stalledStats.dropped_frames > 0, 'the stalled tab\'s scope frames were dropped');
  assert.ok(stalledStats.queued_bytes <= 3 * 1024 * 1024, `${stalledStats.queued_bytes} bytes queued`);
  // Three clients' queues (1 MiB of frames and 2 MiB of events each: kWsDroppableBytes,
  // kWsReliableBytes) and the console's own working set.
  assert.ok(peak1 - rss0 < 3 * 3 * 1024 + 2 * 1024, `grew ${peak1 - rss0} kB in the campaign`);
  assert.ok((peak - peak1) * 1024 < fed2 / 4, `grew ${peak - peak1} kB more with ${fed2} bytes more feed`);
  assert.ok(frames > 3, 'the tab that reads is served meanwhile');
  reader.close();
  stalled.destroy();
});

test('ten tabs at once are all served while the daemon\'s telemetry keeps up', async () => {
  // What the console costs the servo loop on the real clock is measured by
  // bench/web_console.sh (missed periods with 0, 1, 10 and 50 browsers); here, that ten tabs
  // each get their frames and the daemon's sample ring drops nothing for them.
  const gaps0 = (await status()).samples.gaps;
  const t0 = Date.now();
  const pages = await Promise.all(Array.from({ length: 10 },
    (_, i) => h.openPage(chrome, i === 0 ? konsole.url : konsole.base + '/')));
  const t1 = Date.now();
  await pages[0].check('#show-actuators');
  // Plays until every tab has its frames (in virtual time a play is over in a fraction of a
  // second), five at most.
  const framesOf = () => Promise.all(pages.map(async (p) => (await h.shown(p)).frames));
  for (let i = 0; i < 5 && !(await framesOf()).every((f) => f >= 3); ++i) await play(pages[0], 1);
  console.log(`ten tabs opened in ${t1 - t0} ms, played in ${Date.now() - t1} ms`);
  const frames = await Promise.all(pages.map(async (p) => (await h.shown(p)).frames));
  const st = await status();
  console.log(`ten tabs: frames per tab ${frames}; sample ring gaps ${st.samples.gaps - gaps0}`);
  assert.ok(frames.every((f) => f >= 3), `every tab got frames: ${frames}`);
  assert.equal(st.samples.gaps - gaps0, 0, 'the telemetry thread kept up');
  assert.ok(await pages[0].evaluate(() => window.shaketableConsole.scopes.actuators?.samples > 0),
    'the actuators\' scopes, on demand');
  for (const p of pages) assert.deepEqual(p.errors, []);
  // The other nine closed first: a loaded machine's ten renderers can keep the scopes from
  // settling for the screenshot.
  await Promise.all(pages.slice(1).map((p) => p.context().close()));
  await pages[0].locator('#scopes').screenshot({ path: path.join(h.out, 'console-actuators.png'), timeout: 60000 });
  await pages[0].context().close();
});

test('a latched fault shows its text on the page, and reset from the page clears it', async () => {
  // A rig of its own whose emergency stop is pressed at 1 s of rig time, for half a second.
  const rig = await h.startDaemon({ faults: '[{time_s: 1, duration_s: 0.5, kind: estop}]' });
  const own = await h.startConsole(rig.socket);
  try {
    const rigStatus = () => h.request(rig.socket, { cmd: 'status' });
    // The button trips the pressure's first stage: `hydraulics on` fails, and the fault latches.
    assert.throws(() => h.shakectl(rig.socket, 'hydraulics', 'on'), /low pressure not reached/);
    await h.until('the fault to latch', async () => (await rigStatus()).state === 'fault', { timeout: 30000 });
    const page = await h.openPage(chrome, own.url);
    await h.until('the fault banner', () => page.isVisible('#fault'));
    const latched = await rigStatus();
    assert.equal(latched.fault, 'estop', JSON.stringify(latched));
    assert.match(await page.textContent('#fault-text'),
      new RegExp(`^fault estop: ${latched.fault_detail.action}`));
    assert.equal(await page.isVisible('#reset'), true, 'reset is offered to a motion user');
    await h.until('the button released', async () => (await rigStatus()).fault_detail?.cause_present === false);
    await h.until('the page to offer the reset', async () => /cleared: reset$/.test(await page.textContent('#fault-text')));
    assert.doesNotMatch(await page.textContent('#fault-text'), /against/, 'an e-stop has no measured figure');
    await page.screenshot({ path: path.join(h.out, 'console-fault.png'), fullPage: true });

    await page.click('#reset');
    await h.until('the fault to clear', async () => (await rigStatus()).fault === null);
    await h.until('the banner to go', async () => !(await page.isVisible('#fault')));
    await page.click('text=Hydraulics on');
    await h.until('the rig armed again, on the page too', async () =>
      (await rigStatus()).state === 'armed' && (await page.textContent('#state')) === 'armed');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  } finally {
    own.proc.kill('SIGTERM');
    rig.proc.kill('SIGTERM');
  }
});
