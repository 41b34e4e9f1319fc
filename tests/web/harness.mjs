// What the browser tests start: shaketabled on the simulated rig, shaketable-web beside it, and
// Debian's Chromium (playwright-core drives it); and how they read the daemon directly.
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, existsSync, readFileSync, mkdirSync, writeFileSync, chmodSync } from 'node:fs';
import assert from 'node:assert/strict';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export const source = process.env.SHAKE_SOURCE_DIR;
export const build = process.env.SHAKE_BUILD_DIR;
export const out = process.env.SHAKE_WEB_OUT || path.join(build, 'tests', 'web-console');
mkdirSync(out, { recursive: true });
const bin = (name) => path.join(build, 'daemon', name);

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export async function until(what, check, { timeout = 60000, every = 50 } = {}) {
  const end = Date.now() + timeout;
  for (;;) {
    const v = await check();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await sleep(every);
  }
}

/// shaketabled on config/sim.yaml in a fresh folder (virtual time unless told otherwise; with
/// `cpu`, its servo thread pinned to that CPU; with `faults`, the rig's `faults:` list, e.g.
/// '[{time_s: 5, kind: estop}]').
export async function startDaemon({ virtualTime = true, cpu = null, taskset = null, faults = null } = {}) {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'shaketable-web-test-'));
  const socket = path.join(dir, 's.sock');
  let config = path.join(source, 'config', 'sim.yaml');
  if (cpu !== null || faults !== null) {
    let text = readFileSync(config, 'utf8');
    if (cpu !== null) {
      assert.match(text, /^  cpu: -1 /m);
      text = text.replace(/^  cpu: -1 /m, `  cpu: ${cpu} `);
    }
    if (faults !== null) {
      assert.match(text, /^    faults: \[\] /m);
      text = text.replace(/^    faults: \[\] /m, `    faults: ${faults} `);
    }
    config = path.join(dir, 'rig.yaml');
    writeFileSync(config, text);
  }
  const args = ['--config', config, '--socket', socket,
    '--data-dir', path.join(dir, 'data'), '--log-level', 'warn'];
  if (virtualTime) args.push('--virtual-time');
  const proc = taskset === null
    ? spawn(bin('shaketabled'), args, { stdio: ['ignore', 'ignore', 'pipe'] })
    : spawn('taskset', ['-c', taskset, bin('shaketabled'), ...args], { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  let failed = null;
  proc.on('error', (e) => { failed = e; });
  proc.stderr.on('data', (d) => { log += d; });
  await until('the daemon socket', () => existsSync(socket) || proc.exitCode !== null || failed, { timeout: 20000 });
  if (failed) throw failed;
  if (proc.exitCode !== null) throw new Error(`shaketabled exited: ${log}`);
  return { dir, socket, data: path.join(dir, 'data'), proc, log: () => log };
}

/// One request on a connection of its own, the reply parsed.
export function request(socket, body) {
  return new Promise((resolve, reject) => {
    const c = net.createConnection(socket);
    let buf = '';
    c.on('connect', () => c.write(JSON.stringify({ id: 1, ...body }) + '\n'));
    c.on('data', (d) => {
      buf += d;
      const nl = buf.indexOf('\n');
      if (nl >= 0) { c.destroy(); resolve(JSON.parse(buf.slice(0, nl))); }
    });
    c.on('error', reject);
  });
}

export function shakectl(socket, ...args) {
  return execFileSync(bin('shakectl'), socket ? ['--socket', socket, ...args] : args, { encoding: 'utf8' });
}

/// An 8 s synthetic reference of the shipped rig, written as shakectl builds it.
export function reference(dir) {
  const file = path.join(dir, 'ref.csv');
  shakectl(null, 'reference', 'build', '--config', path.join(source, 'config', 'sim.yaml'),
    '--synthetic', '--seed', '1', '--duration-s', '8', '--out', file);
  return file;
}

/// shaketable-web on a free loopback port (with `taskset`, on those CPUs); resolves once it
/// printed its address.
export async function startConsole(socket, extra = [], { taskset = null } = {}) {
  const args = ['--socket', socket, '--listen', '127.0.0.1:0', ...extra];
  const proc = taskset === null
    ? spawn(bin('shaketable-web'), args, { stdio: ['ignore', 'pipe', 'pipe'] })
    : spawn('taskset', ['-c', taskset, bin('shaketable-web'), ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  let stdout = '';
  const line = await new Promise((resolve, reject) => {
    proc.stdout.on('data', (d) => {
      stdout += d;
      const m = stdout.match(/^console: (http:\/\/\S+)\n/m);
      if (m) resolve(m[1]);
    });
    proc.on('error', reject);  // e.g. not built in this tree
    proc.on('exit', (code) => reject(new Error(`shaketable-web exited ${code}: ${log}`)));
  });
  const url = new URL(line);
  return { proc, url: line, base: `${url.protocol}//${url.host}`, host: url.host, port: Number(url.port),
    token: url.searchParams.get('token'), log: () => log };
}

export function rssKiB(pid) {
  const m = readFileSync(`/proc/${pid}/status`, 'utf8').match(/VmRSS:\s+(\d+) kB/);
  return Number(m[1]);
}

export function cpuSeconds(pid) {
  const f = readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
  return (Number(f[11]) + Number(f[12])) / 100;  // utime + stime, clock ticks of 10 ms
}

const CHROMIUM = process.env.SHAKE_CHROMIUM || '/usr/bin/chromium';

/// Headless Chromium; with `cpus` (e.g. "1"), confined to those CPUs at the lowest priority,
/// as browsers on a control-room PC would be beside the target PC's servo loop.
export async function browser({ cpus = null } = {}) {
  let executablePath = CHROMIUM;
  if (cpus !== null) {
    const dir = mkdtempSync(path.join(os.tmpdir(), 'shaketable-web-chromium-'));
    executablePath = path.join(dir, 'chromium');
    writeFileSync(executablePath, `#!/bin/sh\nexec taskset -c ${cpus} nice -n 19 ${CHROMIUM} "$@"\n`);
    chmodSync(executablePath, 0o755);
  }
  return chromium.launch({ executablePath, args: ['--no-sandbox', '--disable-gpu'] });
}

/// A page that records every console error and uncaught exception in `errors`.
export async function openPage(b, url, { viewport = { width: 1400, height: 1000 }, timeout = 30000 } = {}) {
  const context = await b.newContext({ viewport });
  const page = await context.newPage();
  page.errors = [];
  page.on('console', (m) => { if (m.type() === 'error') page.errors.push(m.text()); });
  page.on('pageerror', (e) => page.errors.push(String(e)));
  await page.goto(url, { timeout });
  await page.waitForSelector('body[data-ready="yes"]', { timeout });
  return page;
}

export const shown = (page) => page.evaluate(() => {
  const c = window.shaketableConsole;
  return { role: c.session.role, motion: c.motion, status: c.status, frames: c.frames,
    scopes: Object.fromEntries(Object.entries(c.scopes).map(([k, s]) => [k, { samples: s.samples, lostDaemon: s.lostDaemon }])),
    iterations: c.iterations.length, lastReply: c.lastReply };
});

/// Pixels of each canvas under `selector` drawn in a trace's colour (r, g, b within 40 of it):
/// 0 when no sample of that trace was drawn (the axes and grid are grey and black).
export const tracePixels = (page, selector, [r, g, b]) => page.evaluate(({ sel, rgb }) => {
  const counts = [];
  for (const canvas of document.querySelectorAll(sel)) {
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - rgb[0]) < 40 && Math.abs(data[i + 1] - rgb[1]) < 40 &&
          Math.abs(data[i + 2] - rgb[2]) < 40 && data[i + 3] > 200) ++n;
    }
    counts.push(n);
  }
  return counts;
}, { sel: selector, rgb: [r, g, b] });

/// A client's WebSocket frame: `opcode` (1 text, 0xa pong), masked as a client's must be.
export function maskedFrame(opcode, payload) {
  const data = Buffer.from(payload);
  const mask = Buffer.from([1, 2, 3, 4]);
  return Buffer.concat([Buffer.from([0x80 | opcode, 0x80 | data.length]), mask,
    Buffer.from(data.map((b, i) => b ^ mask[i % 4]))]);
}

/// A raw WebSocket connection to the console's /ws, upgraded as the page's own would be.
export async function rawSocket(konsole, cookie) {
  const socket = net.createConnection(konsole.port, '127.0.0.1');
  await new Promise((resolve, reject) => { socket.on('connect', resolve); socket.on('error', reject); });
  socket.write(`GET /ws HTTP/1.1\r\nHost: ${konsole.host}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n` +
    `Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: ${konsole.base}\r\n` +
    `Cookie: ${cookie}\r\n\r\n`);
  return socket;
}

/// A WebSocket client of the console's live feed that reads and parses every message, as a
/// tab does, without drawing: `messages` and `bytes` count what it got. Node 20 has no
/// WebSocket client; this one speaks only what the console sends (unmasked text frames, their
/// continuations, pings, which it answers).
export async function feedReader(konsole, cookie) {
  const socket = await rawSocket(konsole, cookie);
  const reader = { messages: 0, bytes: 0, close: () => socket.destroy(),
    send: (text) => socket.write(maskedFrame(1, text)) };
  let buf = Buffer.alloc(0);
  let upgraded = false;
  let message = [];
  socket.on('data', (d) => {
    buf = Buffer.concat([buf, d]);
    reader.bytes += d.length;
    if (!upgraded) {
      const end = buf.indexOf('\r\n\r\n');
      if (end < 0) return;
      upgraded = true;
      buf = buf.subarray(end + 4);
    }
    for (;;) {
      if (buf.length < 2) return;
      let len = buf[1] & 0x7f;
      let at = 2;
      if (len === 126) { if (buf.length < 4) return; len = buf.readUInt16BE(2); at = 4; }
      else if (len === 127) { if (buf.length < 10) return; len = Number(buf.readBigUInt64BE(2)); at = 10; }
      if (buf.length < at + len) return;
      const opcode = buf[0] & 0x0f;
      const fin = (buf[0] & 0x80) !== 0;
      const payload = buf.subarray(at, at + len);
      buf = buf.subarray(at + len);
      if (opcode === 1 || opcode === 0) {
        message.push(Buffer.from(payload));
        if (fin) {
          JSON.parse(Buffer.concat(message).toString('utf8'));
          reader.messages += 1;
          message = [];
        }
      }
      if (opcode === 9) socket.write(maskedFrame(0xa, payload));  // ping: pong, same payload
    }
  });
  return reader;
}
