// The console's page: the daemon's status and events from the live feed (/ws), scopes drawn
// with uPlot from min/max envelopes, commands posted to /api/command with the CSRF token.
'use strict';

const WINDOW_S = 20;  // rig seconds a scope shows
const state = {
  session: null, status: {}, motion: false, scopes: {}, iterations: [], campaigns: [],
  frames: 0, droppedPage: 0, lastReply: null,
};
window.shaketableConsole = state;  // what the page shows, for its browser tests

const $ = (id) => document.getElementById(id);
const fmt = (v, d = 2) => (v === null || v === undefined || Number.isNaN(v) ? '-' : Number(v).toFixed(d));
const pct = (v) => (v === null || v === undefined ? '-' : (100 * v).toFixed(2) + ' %');

function note(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = !text;
}

async function command(body) {
  const res = await fetch('/api/command', {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', 'X-CSRF-Token': state.session.csrf },
    body: JSON.stringify(body),
    credentials: 'same-origin',
  });
  const reply = await res.json().catch(() => ({}));
  if (res.status === 202) note(`'${body.cmd}' sent; its reply comes when the job ends`);
  else if (!res.ok) note(`'${body.cmd}' refused: ${reply.error || res.status}`);
  else if (reply.ok === false) note(`'${body.cmd}': ${reply.error.code}: ${reply.error.message}`);
  else note(`'${body.cmd}': done`);
  return { status: res.status, reply };
}
window.shaketableCommand = command;

function showRole() {
  const s = state.session;
  const motion = s.role === 'operator' && s.console_may_move;
  state.motion = motion;
  $('role').textContent = s.role === 'operator'
    ? (motion ? `operator (motion, as ${s.console_user})` : `operator, but the console's user ${s.console_user} may not move the table`)
    : 'viewer: watch, Stop and Abort';
  for (const el of document.querySelectorAll('.motion')) el.hidden = !motion;
  $('login').hidden = s.role === 'operator' || !s.password_login;
  $('login-hint').textContent = s.role === 'operator' ? ''
    : 'motion needs the address with the token the console printed' + (s.password_login ? ', or the password' : '');
}

function showStatus(st) {
  state.status = st;
  $('rig').textContent = st.rig || '-';
  const badge = $('state');
  badge.textContent = st.state || '-';
  badge.className = 'badge ' + (st.state || '');
  $('hydraulics').textContent = st.hydraulics || '-';
  $('supply').textContent = st.supply_pressure_mpa === undefined ? '-' : fmt(st.supply_pressure_mpa, 2) + ' MPa';
  $('servo').textContent = st.servo_mode || '-';
  $('job').textContent = st.job || 'none';
  $('run').textContent = st.run ? `${st.run.id} / ${st.run.index}` : '-';
  if (st.loop) $('loop').textContent = `${st.loop.missed} missed, p99 ${fmt(st.loop.wakeup_us.p99, 0)} us`;
  $('data-dir').textContent = st.data_dir || '-';
  const f = st.fault_detail;
  $('fault').hidden = !f;
  if (f) {
    $('fault-text').textContent = `fault ${f.fault}: ${f.action}` + (f.actuator ? ` (${f.actuator})` : '') +
      (f.limit ? `, ${fmt(f.value, 4)} against ${fmt(f.limit, 4)}` : '') +  // an e-stop has no figure
      (f.cause_present ? ', still present' : ', cleared: reset');
  }
  if (!st.job) $('progress').textContent = '-';
}

function showEvent(e) {
  const li = document.createElement('li');
  const text = JSON.stringify(e);
  li.textContent = text.length > 240 ? text.slice(0, 240) + ' ...' : text;
  const log = $('event-log');
  log.prepend(li);
  while (log.children.length > 50) log.lastChild.remove();
  if (e.event === 'progress') $('progress').textContent = `${e.stage} ${(100 * e.fraction).toFixed(0)} %`;
  if (e.event === 'iteration') {
    if (e.k === 0) state.iterations = [];
    state.iterations.push(e);
    showIterations();
  }
  if (e.event === 'job') {
    state.lastJob = e;
    const r = e.reply || {};
    const how = r.result || (r.ok ? 'done' : (r.error && r.error.code) || 'failed');
    $('last-job').textContent = `${e.job} ended: ${how}` + (r.reason ? ` (${r.reason})` : '') +
      (r.worst_rmse_rel !== undefined ? `, worst relative RMSE ${pct(r.worst_rmse_rel)}` : '');
    if (r.out) showReportLink(r.out);
  }
}

function showReportLink(out) {
  const name = out.split('/').filter(Boolean).pop();
  $('report-link').innerHTML = '';
  const a = document.createElement('a');
  a.href = '/report/' + encodeURIComponent(name);
  a.target = '_blank';
  a.textContent = `report of ${name}`;
  $('report-link').append(a);
}

const worst = (e) => Math.max(...e.rmse_rel);
function runsTo(iters, thr) {
  const hit = iters.find((e) => worst(e) <= thr);
  return hit ? hit.table_runs : null;
}

let rmsePlot = null;
function showIterations() {
  const it = state.iterations;
  const body = $('iterations').tBodies[0];
  body.innerHTML = '';
  for (const e of it) {
    const tr = body.insertRow();
    tr.insertCell().textContent = e.k;
    tr.insertCell().textContent = e.table_runs;
    tr.insertCell().textContent = pct(worst(e));
    tr.insertCell().textContent = e.rmse_rel.map((v) => (100 * v).toFixed(1)).join(' ');
  }
  const r = [0.10, 0.05, 0.03].map((t) => runsTo(it, t));
  $('runs-to').textContent = `table runs to 10 / 5 / 3 %: ${r.map((v) => (v === null ? '-' : v)).join(' / ')}`;
  const data = [it.map((e) => e.k), it.map((e) => 100 * worst(e))];
  if (!window.uPlot) return;
  if (!rmsePlot) {
    rmsePlot = new uPlot({ width: 420, height: 180, title: 'worst relative RMSE (%)',
      scales: { x: { time: false }, y: { distr: 3 } },
      series: [{ label: 'k' }, { label: 'worst %', stroke: '#c40', width: 2, points: { show: true } }] },
    data, $('rmse-plot'));
  } else rmsePlot.setData(data);
}

function showCampaigns(rows) {
  state.campaigns = rows;
  const body = $('campaigns').tBodies[0];
  body.innerHTML = '';
  for (const c of rows) {
    const tr = body.insertRow();
    tr.insertCell().textContent = c.name;
    tr.insertCell().textContent = c.result || '-';
    tr.insertCell().textContent = c.method || '-';
    tr.insertCell().textContent = c.runs || '-';
    tr.insertCell().textContent = pct(c.worst_rmse_rel);
    const to = c.table_runs_to || {};
    tr.insertCell().textContent = ['10%', '5%', '3%'].map((k) => (to[k] === null || to[k] === undefined ? '-' : to[k])).join(' / ');
    const cell = tr.insertCell();
    const a = document.createElement('a');
    a.href = '/report/' + encodeURIComponent(c.name);
    a.target = '_blank';
    a.textContent = c.report ? 'open' : 'make';
    cell.append(a);
  }
}

// --- scopes ----------------------------------------------------------------------------------
// A scope holds, per trace, the min and max of each bucket; uPlot fills the band between.
function scopeGroups(frame) {
  if (frame.scope === 'channels') {
    const groups = [];
    const units = (state.status && state.status.channel_units) || [];
    for (let i = 0; i + 1 < frame.signals.length; i += 2) {
      // achieved first (broad), the reference over it (thin, dark); a rotation's in rad/s^2
      groups.push({ title: frame.signals[i].replace('.reference', ''), unit: units[i / 2] || 'g', members: [i + 1, i],
        names: ['achieved', 'reference'], colors: ['#39f', '#111'], widths: [2.5, 1] });
    }
    groups.push({ title: 'supply pressure', unit: 'MPa', members: [frame.signals.length - 1], names: ['supply'], colors: ['#393'] });
    return groups;
  }
  const groups = [];
  for (const what of ['displacement', 'pressure', 'valve']) {
    const members = frame.signals.map((s, i) => [s, i]).filter(([s]) => s.endsWith('.' + what)).map(([, i]) => i);
    groups.push({ title: 'actuator ' + what, unit: { displacement: 'm', pressure: 'MPa', valve: '' }[what], members,
      names: members.map((i) => frame.signals[i].split('.')[0]), colors: members.map((_, k) => `hsl(${(k * 47) % 360},60%,45%)`) });
  }
  return groups;
}

function makeScope(frame) {
  const holder = frame.scope === 'channels' ? $('channel-scopes') : $('actuator-scopes');
  holder.innerHTML = '';
  const scope = { t: [], min: frame.signals.map(() => []), max: frame.signals.map(() => []),
    signals: frame.signals, groups: scopeGroups(frame), plots: [], dirty: false, samples: 0,
    lostDaemon: 0, droppedConsole: 0 };
  for (const g of scope.groups) {
    const div = document.createElement('div');
    div.className = 'scope';
    div.dataset.title = g.title;
    holder.append(div);
    const series = [{ label: 't (s)' }];
    const bands = [];
    g.members.forEach((m, k) => {
      const color = g.colors[k];
      const width = g.widths ? g.widths[k] : 1.5;
      series.push({ label: g.names[k] + ' max', stroke: color, width });
      series.push({ label: g.names[k] + ' min', stroke: color, width });
      bands.push({ series: [series.length - 2, series.length - 1], fill: color + '55' });
    });
    const plot = new uPlot({ width: 460, height: 200, title: `${g.title} (${g.unit})`, scales: { x: { time: false } },
      legend: { show: false }, series, bands: bands.map((b) => ({ ...b, fill: 'rgba(80,80,80,0.15)' })) }, [[]], div);
    const values = document.createElement('div');
    values.className = 'values';
    div.append(values);
    scope.plots.push({ plot, group: g, values });
  }
  state.scopes[frame.scope] = scope;
  $('bucket').textContent = frame.bucket_ticks;
  return scope;
}

function addFrame(frame) {
  let scope = state.scopes[frame.scope];
  if (!scope || scope.signals.join() !== frame.signals.join()) scope = makeScope(frame);
  for (let b = 0; b < frame.t.length; ++b) {
    scope.t.push(frame.t[b]);
    for (let s = 0; s < frame.signals.length; ++s) {
      scope.min[s].push(frame.min[s][b]);
      scope.max[s].push(frame.max[s][b]);
    }
  }
  scope.samples += frame.t.length;
  scope.lostDaemon = frame.lost_daemon;
  scope.droppedConsole = frame.dropped_console;
  const end = scope.t[scope.t.length - 1];
  let cut = 0;
  while (cut < scope.t.length && scope.t[cut] < end - WINDOW_S) ++cut;
  if (cut > 0) {
    scope.t.splice(0, cut);
    for (let s = 0; s < scope.signals.length; ++s) { scope.min[s].splice(0, cut); scope.max[s].splice(0, cut); }
  }
  scope.dirty = true;
  state.frames += 1;
}

function draw() {
  for (const scope of Object.values(state.scopes)) {
    if (!scope.dirty) continue;
    scope.dirty = false;
    for (const { plot, group, values } of scope.plots) {
      const data = [scope.t];
      const shown = [];
      const last = [];
      for (const m of group.members) {
        data.push(scope.max[m], scope.min[m]);
        // The newest bucket with a value (a hole, samples lost, shows as a break, not here).
        let i = scope.max[m].length - 1;
        while (i >= 0 && scope.max[m][i] === null) --i;
        const lo = i >= 0 ? scope.min[m][i] : null;
        const hi = i >= 0 ? scope.max[m][i] : null;
        last.push([lo, hi]);
        shown.push(`${scope.signals[m]} ${lo === null ? 'null' : fmt(lo, 4)} .. ${hi === null ? 'null' : fmt(hi, 4)}`);
      }
      plot.setData(data);
      values.textContent = shown.join('  |  ');
      values.dataset.last = JSON.stringify(last);
    }
  }
  const lost = Object.entries(state.scopes).map(([name, s]) =>
    `${name}: ${s.lostDaemon} samples lost by the daemon's stream, ${s.droppedConsole} buckets by the console, ${state.droppedPage} frames by this page's link`);
  $('lost').textContent = lost.length ? 'lost: ' + lost.join('; ') : 'lost: -';
  requestAnimationFrame(() => setTimeout(draw, 200));
}

// --- the live feed ---------------------------------------------------------------------------
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onmessage = (m) => {
    const msg = JSON.parse(m.data);
    switch (msg.type) {
      case 'hello':
        if (msg.status) showStatus(msg.status);
        for (const e of msg.recent || []) showEvent(e);
        state.iterations = msg.iterations || [];
        showIterations();
        showCampaigns(msg.campaigns || []);
        $('daemon-down').hidden = msg.daemon.connected;
        $('daemon-down').textContent = msg.daemon.connected ? '' : `the daemon is not reachable: ${msg.daemon.error}`;
        if ($('show-actuators').checked) ws.send(JSON.stringify({ actuators: true }));
        document.body.dataset.ready = 'yes';
        break;
      case 'status': showStatus(msg.status); break;
      case 'event': showEvent(msg.event); break;
      case 'scope': addFrame(msg); break;
      case 'campaigns': showCampaigns(msg.campaigns); break;
      case 'dropped': state.droppedPage += msg.frames; break;
      case 'reply': state.lastReply = msg; break;
      case 'daemon':
        $('daemon-down').hidden = msg.connected;
        $('daemon-down').textContent = msg.connected ? '' : `the daemon is not reachable: ${msg.error}`;
        break;
      default: break;
    }
  };
  ws.onclose = () => { document.body.dataset.ready = 'no'; setTimeout(connect, 1000); };
  state.ws = ws;
}

async function main() {
  const res = await fetch('/api/session', { credentials: 'same-origin' });
  state.session = await res.json();
  showRole();
  $('stop').onclick = () => command({ cmd: 'stop' });
  $('abort').onclick = () => command({ cmd: 'abort' });
  $('reset').onclick = () => command({ cmd: 'reset', valve_checked: $('valve-checked').checked });
  for (const b of document.querySelectorAll('button[data-cmd]')) b.onclick = () => command(JSON.parse(b.dataset.cmd));
  $('campaign-form').onsubmit = (ev) => {
    ev.preventDefault();
    const body = { cmd: 'campaign', reference: $('c-reference').value, method: $('c-method').value,
      iterations: Number($('c-iterations').value), out: $('c-out').value };
    if ($('c-frf').value) body.frf = $('c-frf').value; else body.identify = true;
    command(body);
  };
  $('set-form').onsubmit = (ev) => {
    ev.preventDefault();
    command({ cmd: 'set', path: $('s-path').value, value: Number($('s-value').value) });
  };
  $('login').onsubmit = async (ev) => {
    ev.preventDefault();
    const r = await fetch('/api/login', { method: 'POST', credentials: 'same-origin',
      headers: { 'Content-Type': 'application/json', 'X-CSRF-Token': state.session.csrf },
      body: JSON.stringify({ password: $('password').value }) });
    if (r.ok) location.reload(); else note('login refused');
  };
  $('show-actuators').onchange = (ev) => {
    if (state.ws && state.ws.readyState === 1) state.ws.send(JSON.stringify({ actuators: ev.target.checked }));
    if (!ev.target.checked) { $('actuator-scopes').innerHTML = ''; delete state.scopes.actuators; }
  };
  connect();
  draw();
}

window.addEventListener('DOMContentLoaded', main);
