// The console's cost with 0, 1, 10 and 50 browsers connected during a campaign on the real
// clock: its CPU and memory, and the servo loop's missed periods with and without them.
// Run by bench/web_console.sh (which builds first); prints a Markdown table.
//
// The servo thread alone on CPU 0, everything else on CPU 1 (a target PC with its servo CPU
// isolated); the browsers on CPU 1 at the lowest priority, standing in for the control-room
// PC (docs/operator-guide.md, "The web console").
import path from 'node:path';
import * as h from '../tests/web/harness.mjs';

const counts = (process.env.SHAKE_WEB_BROWSERS || '0,1,10,50,0').split(',').map(Number);
const ITERATIONS = 2;

// The FRF and the reference, made once on a virtual-time daemon (seconds, not minutes).
const prep = await h.startDaemon();
const ref = path.join(prep.dir, 'ref.csv');
h.shakectl(null, 'reference', 'build', '--config', path.join(h.source, 'config', 'sim.yaml'),
  '--synthetic', '--seed', '1', '--duration-s', '4', '--out', ref);
const frf = path.join(prep.dir, 'frf.csv');
h.shakectl(prep.socket, 'hydraulics', 'on');
h.shakectl(prep.socket, 'identify', '--save-frf', frf);
prep.proc.kill('SIGTERM');

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length ? s[Math.floor(s.length / 2)] : 0; };
const rows = [];
for (const n of counts) {
  const daemon = await h.startDaemon({ virtualTime: false, cpu: 0, taskset: '1' });
  const con = await h.startConsole(daemon.socket, [], { taskset: '1' });
  const browser = n > 0 ? await h.browser({ cpus: '1' }) : null;
  try {
    h.shakectl(daemon.socket, 'hydraulics', 'on');
    // Up to ten Chromium tabs; past ten, the rest are feed readers (a tab's traffic, read and
    // parsed, without its drawing): fifty renderers on the one CPU left beside the servo
    // loop's did not finish loading in 6 minutes, and in a lab they are fifty other PCs.
    const tabs = Math.min(n, 10);
    const pages = [];
    for (let i = 0; i < tabs; i += 5) {
      pages.push(...await Promise.all(Array.from({ length: Math.min(5, tabs - i) },
        (_, k) => h.openPage(browser, i + k === 0 ? con.url : con.base + '/', { timeout: 180000 }))));
    }
    if (n > 0) await pages[0].check('#show-actuators', { timeout: 180000 });
    const cookie = n > tabs ? (await fetch(con.base + '/')).headers.get('set-cookie').split(';')[0] : '';
    const readers = await Promise.all(Array.from({ length: n - tabs }, () => h.feedReader(con, cookie)));
    await h.sleep(1000);
    const s0 = await h.request(daemon.socket, { cmd: 'status' });
    const cpu0 = h.cpuSeconds(con.proc.pid);
    const t0 = Date.now();
    let peak = h.rssKiB(con.proc.pid);
    const sampling = setInterval(() => { peak = Math.max(peak, h.rssKiB(con.proc.pid)); }, 100);
    h.shakectl(daemon.socket, 'campaign', '--reference', ref, '--frf', frf, '--iterations', String(ITERATIONS),
      '--out', path.join(daemon.data, `load-${n}`));
    clearInterval(sampling);
    const wall = (Date.now() - t0) / 1000;
    const cpu = h.cpuSeconds(con.proc.pid) - cpu0;
    const s1 = await h.request(daemon.socket, { cmd: 'status' });
    const frames = await Promise.all(pages.map(async (p) => (await h.shown(p)).frames));
    const readerMessages = readers.map((r) => r.messages);
    for (const r of readers) r.close();
    rows.push({ n, tabs, readers: readers.length, readerMessages: median(readerMessages) / wall, wall, cpu: 100 * cpu / wall, rss: peak / 1024, ticks: s1.loop.ticks - s0.loop.ticks,
      missed: s1.loop.missed - s0.loop.missed, p99: s1.loop.wakeup_us.p99, max: s1.loop.wakeup_us.max,
      frames: median(frames) / wall });
    console.error(`${n} browsers: ${JSON.stringify(rows.at(-1))}`);
  } finally {
    await browser?.close();
    con.proc.kill('SIGTERM');
    daemon.proc.kill('SIGTERM');
    await h.sleep(500);
  }
}

console.log('| browsers (tabs + feed readers) | campaign wall time | console CPU (one core) | console RSS, peak | servo ticks | missed periods | wake-up p99 / max | scope frames per tab per s (median) | messages per reader per s (median) |');
console.log('| --- | --- | --- | --- | --- | --- | --- | --- | --- |');
for (const r of rows) {
  console.log(`| ${r.n} (${r.tabs} + ${r.readers}) | ${r.wall.toFixed(1)} s | ${r.cpu.toFixed(1)} % | ${r.rss.toFixed(1)} MiB | ${r.ticks} | ${r.missed} | ` +
    `${r.p99.toFixed(0)} / ${r.max.toFixed(0)} us | ${r.tabs ? r.frames.toFixed(1) : '-'} | ${r.readers ? r.readerMessages.toFixed(1) : '-'} |`);
}
