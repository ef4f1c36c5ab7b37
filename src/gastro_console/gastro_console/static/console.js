// gastro console page: one WebSocket for display frames, POST /api/action for the controls.
'use strict';
(function () {
  const COLORS = ['#d62728', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#17becf'];
  const GROUP_OF = {estop: 'estop', estop_release: 'estop', wave_start: 'wave', wave_stop: 'wave',
    wave_restart: 'wave', controller: 'controller', health_reset: 'controller',
    record_start: 'record', record_stop: 'record', record_acknowledge: 'record'};
  const state = {layout: null, t: [], lines: {}, plots: [], frames: 0, rows: 0, dirty: false,
    windowS: 60, lastT: null, t0: null};
  window.gastroConsole = state;  // read by the browser test

  // x tick steps (s): whole seconds and minutes, so every tick label is exact in m:ss
  const TICK_STEPS_S = [1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600, 7200, 14400];
  const $ = (id) => document.getElementById(id);
  const text = (id, value) => { const el = $(id); if (el) el.textContent = value; };

  // every plot's x: time since the run began, in m:ss
  function timeSeries() { return {label: 'since start', value: (u, v) => (v === null ? '-' : fmtElapsed(v))}; }
  function timeAxis() {
    return {label: 'time since the run began (m:ss)', space: tickSpace, incrs: TICK_STEPS_S,
      values: (u, splits) => splits.map((v) => fmtElapsed(v))};
  }

  function buildPlots(layout) {
    const section = $('plots');
    const segments = [];
    for (const ch of layout.channels) {
      const seg = layout.segments[ch] || ch;
      let entry = segments.find((s) => s.name === seg);
      if (!entry) { entry = {name: seg, channels: []}; segments.push(entry); }
      entry.channels.push(ch);
    }
    state.plots = segments.map((segment) => {
      const box = document.createElement('div');
      box.className = 'plot';
      const title = document.createElement('div');
      title.className = 'plot-title';
      title.textContent = segment.name;
      box.appendChild(title);
      section.appendChild(box);
      const series = [timeSeries()];
      const keys = [];
      segment.channels.forEach((ch) => {
        const color = COLORS[layout.channels.indexOf(ch) % COLORS.length];
        series.push({label: `${ch} ref`, stroke: color, dash: [6, 4], width: 1});
        series.push({label: `${ch} meas`, stroke: color, width: 2});
        keys.push(`${ch}/reference`, `${ch}/measured`);
      });
      const width = Math.max(400, section.clientWidth - 20);
      const plot = new uPlot({width: width, height: 150, series: series,
        scales: {x: {time: false}, y: {range: [0, layout.displacement_max_m * 1e3]}},
        axes: [timeAxis(), {label: 'mm', space: 12, splits: () => [0, 6, 12, 18]}],
        legend: {show: true}},
      [[]].concat(keys.map(() => [])), box);
      return {plot: plot, keys: keys};
    });
    // every channel's contact force (measured or estimated), where the graph publishes it
    const box = document.createElement('div');
    box.className = 'plot';
    box.id = 'contact-plot';
    const title = document.createElement('div');
    title.className = 'plot-title';
    title.textContent = 'contact force (N), where <ch>/contact_force is published';
    box.appendChild(title);
    section.appendChild(box);
    const series = [timeSeries()];
    const keys = [];
    layout.channels.forEach((ch, index) => {
      series.push({label: ch, stroke: COLORS[index % COLORS.length], width: 2});
      keys.push(`${ch}/contact`);
    });
    const contact = new uPlot({width: Math.max(400, section.clientWidth - 20), height: 150,
      series: series, scales: {x: {time: false}, y: {auto: true}},
      axes: [timeAxis(), {label: 'N', space: 12}], legend: {show: true}},
    [[]].concat(keys.map(() => [])), box);
    state.plots.push({plot: contact, keys: keys});
  }

  function buildBars(layout) {
    const bars = $('bars');
    bars.innerHTML = '';
    const head = document.createElement('div');
    head.className = 'bar-row';
    head.innerHTML = `<b>ch</b><b>vacuum (to ${(layout.vacuum_min_pa / 1e3).toFixed(0)} kPa)</b>` +
      `<b>pressure (to ${(layout.pressure_max_pa / 1e3).toFixed(0)} kPa)</b><b>kPa</b>`;
    bars.appendChild(head);
    for (const ch of layout.channels) {
      const row = document.createElement('div');
      row.className = 'bar-row';
      row.innerHTML = `<span>${ch}</span><div class="bar vacuum"><div id="vac-${ch}"></div></div>` +
        `<div class="bar pressure"><div id="pres-${ch}"></div></div><span id="kpa-${ch}">-</span>`;
      bars.appendChild(row);
    }
  }

  function buildControls(layout) {
    const select = $('controller-choice');
    const controller = layout.actions.find((a) => a.id === 'controller');
    select.innerHTML = '';
    for (const choice of (controller ? controller.choices : [])) {
      const option = document.createElement('option');
      option.value = choice;
      option.textContent = choice;
      select.appendChild(option);
    }
    document.querySelectorAll('button[data-action]').forEach((button) => {
      button.onclick = () => act(button.dataset.action);
    });
  }

  // this start's token (inside the page: a page of another origin cannot read it); every
  // action carries it, and the WebSocket URL too (needed when the console listens beyond loopback)
  const TOKEN = document.querySelector('meta[name="gastro-token"]').content;
  const CONFIRM_TEXT = {estop_release: 'Release the emergency stop? The actuation node re-arms ' +
    'the air and the controller may drive the channels again.'};

  async function postAction(body) {
    const response = await fetch('/api/action', {method: 'POST',
      headers: {'Content-Type': 'application/json', 'X-Gastro-Token': TOKEN},
      body: JSON.stringify(body)});
    return response.json();
  }

  async function act(action) {
    const group = GROUP_OF[action];
    const body = {action: action};
    if (action === 'controller') body.value = $('controller-choice').value;
    const reply = $(`reply-${group}`);
    reply.className = 'reply';
    reply.textContent = `${action}: waiting for the node ...`;
    try {
      let result = await postAction(body);
      if (result.outcome === 'confirm') {
        // the deliberate second step: the console does it only if this comes back in time
        if (!window.confirm(CONFIRM_TEXT[action] || `${action}?`)) {
          reply.className = 'reply refused';
          reply.textContent = `${action}: cancelled here, nothing sent`;
          return;
        }
        result = await postAction(Object.assign({confirm: result.confirm}, body));
      }
      reply.className = `reply ${result.outcome}`;
      const who = result.outcome === 'rejected' ? 'console' : (result.target || 'node');
      reply.textContent = `${action}: ${result.outcome} (${who}): ${result.message}`;
      if (result.availability) applyAvailability(result.availability);
    } catch (error) {
      reply.className = 'reply timeout';
      reply.textContent = `${action}: no answer from the console (${error})`;
    }
  }

  function applyAvailability(availability) {
    const reasons = {};
    for (const [id, entry] of Object.entries(availability)) {
      const button = $(`action-${id}`);
      if (button) {
        button.disabled = !entry.available;
        button.title = entry.available ? '' : entry.reason;
      }
      if (id === 'controller') $('controller-choice').disabled = !entry.available;
      if (!entry.available) reasons[GROUP_OF[id]] = entry.reason;
    }
    for (const group of ['estop', 'wave', 'controller', 'record']) {
      text(`reason-${group}`, reasons[group] ? `unavailable: ${reasons[group]}` : '');
    }
  }

  const known = (t) => t !== null && t !== undefined;
  // time since the run began: m:ss (h:mm:ss past an hour), tenths below a minute's span
  function fmtElapsed(seconds, tenths) {
    const sign = seconds < 0 ? '-' : '';
    let rest = Math.abs(seconds);
    const h = Math.floor(rest / 3600); rest -= 3600 * h;
    const m = Math.floor(rest / 60); rest -= 60 * m;
    const sec = tenths ? rest.toFixed(1).padStart(4, '0') : String(Math.floor(rest + 1e-6)).padStart(2, '0');
    return h ? `${sign}${h}:${String(m).padStart(2, '0')}:${sec}` : `${sign}${m}:${sec}`;
  }
  // the clock time (sim or wall) as a date, for the tooltips
  function fmtClock(t) { return known(t) ? new Date(t * 1000).toISOString().replace('T', ' ').replace('Z', ' UTC') : '-'; }
  function fmtTime(t) {
    if (!known(t)) return '-';
    return known(state.t0) ? `+${fmtElapsed(t - state.t0, true)}` : fmtClock(t);
  }
  // x ticks never overlap: uPlot keeps ticks at least this far apart, the widest label plus a gap
  let measure = null;
  function tickSpace(u, axis, min, max) {
    measure = measure || document.createElement('canvas').getContext('2d');
    measure.font = u.axes[axis].font ? u.axes[axis].font[0] : '12px sans-serif';
    const widest = Math.max(...[min, max, (min + max) / 2].map((v) => measure.measureText(fmtElapsed(v)).width));
    return Math.ceil(widest) + 24;
  }

  function applySummary(s) {
    const time = $('time');
    if (known(s.time.now_s) && known(s.time.run_start_s)) {
      time.textContent = `${fmtElapsed(s.time.now_s - s.time.run_start_s, true)} since start (${s.time.source})`;
    } else {
      time.textContent = `no run yet (${s.time.source})`;
    }
    time.title = `clock time ${fmtClock(s.time.now_s)} (${s.time.source}); the run began at ${fmtClock(s.time.run_start_s)}`;
    text('controller-state', s.controller.active ?
      `${s.controller.active} (${s.controller.trigger})` : (s.controller.state || 'no controller heard'));
    text('wave-state', s.wave.state ? `${s.wave.state} (${s.wave.preset} ${s.wave.wave})` : 'no sequencer heard');
    text('recording-state', s.recording.state || 'no recorder heard');
    text('recording-bag', s.recording.bag ? `${s.recording.bag} (${s.recording.messages} msgs)` : '');
    const estop = $('estop-state');
    estop.textContent = s.estop.state || 'no actuation node heard';
    estop.style.color = s.estop.latched ? '#f66' : '';
    for (const bar of s.bars) {
      const p = Math.min(1, Math.max(0, bar.pressure_pa / state.layout.pressure_max_pa));
      const v = Math.min(1, Math.max(0, bar.vacuum_pa / state.layout.vacuum_min_pa));
      const pres = $(`pres-${bar.channel}`); if (pres) pres.style.width = `${(p * 100).toFixed(1)}%`;
      const vac = $(`vac-${bar.channel}`); if (vac) vac.style.width = `${(v * 100).toFixed(1)}%`;
      text(`kpa-${bar.channel}`, `+${(bar.pressure_pa / 1e3).toFixed(1)} / ${(bar.vacuum_pa / 1e3).toFixed(1)}`);
    }
    fillTable('alarms', s.alarms.map((a) => [fmtTime(a.since_s), a.category, a.level, a.name, a.message, a.level]));
    fillTable('cleared', s.cleared.map((a) => [fmtTime(a.since_s), fmtTime(a.cleared_s), a.category, a.name, a.message, '']));
  }

  function fillTable(id, rows) {
    const body = document.querySelector(`#${id} tbody`);
    body.innerHTML = '';
    if (!rows.length) {
      const tr = document.createElement('tr');
      tr.innerHTML = '<td colspan="5">none</td>';
      body.appendChild(tr);
    }
    for (const row of rows) {
      const tr = document.createElement('tr');
      tr.className = row[5];
      for (const cell of row.slice(0, 5)) {
        const td = document.createElement('td');
        td.textContent = cell;
        tr.appendChild(td);
      }
      body.appendChild(tr);
    }
  }

  function applyFrame(frame) {
    state.frames += 1;
    const t0 = frame.summary.time.run_start_s;
    if (frame.reset || (known(t0) && t0 !== state.t0)) { state.t = []; state.lines = {}; }
    if (known(t0)) state.t0 = t0;
    if (frame.t.length) {
      state.t.push(...frame.t);
      for (const [name, values] of Object.entries(frame.lines)) {
        if (!state.lines[name]) state.lines[name] = [];
        // displacements in m are shown in mm; contact forces stay in N
        const scale = name.endsWith('/contact') ? 1 : 1e3;
        state.lines[name].push(...values.map((v) => (v === null ? null : v * scale)));
      }
      const last = state.t[state.t.length - 1];
      let drop = 0;
      while (drop < state.t.length && state.t[drop] < last - state.windowS) drop += 1;
      if (drop) {
        state.t.splice(0, drop);
        for (const name of Object.keys(state.lines)) state.lines[name].splice(0, drop);
      }
      state.rows = state.t.length;
      state.lastT = last - state.t0;  // since the run began
      state.dirty = true;
    }
    applySummary(frame.summary);
    applyAvailability(frame.availability);
  }

  function draw() {
    if (state.dirty) {
      state.dirty = false;
      for (const entry of state.plots) {
        const since = state.t.map((t) => t - state.t0);
        entry.plot.setData([since].concat(entry.keys.map((k) => state.lines[k] || [])));
      }
    }
    window.requestAnimationFrame(draw);
  }

  function connect() {
    const socket = new WebSocket(`ws://${window.location.host}/ws?token=${encodeURIComponent(TOKEN)}`);
    socket.onopen = () => { $('connection').textContent = 'live'; $('connection').className = 'pill live'; };
    socket.onclose = () => {
      $('connection').textContent = 'console lost: reconnecting';
      $('connection').className = 'pill down';
      // a console started again has a new token: this page's is refused, only a reload helps
      fetch('/api/state', {headers: {'X-Gastro-Token': TOKEN}}).then((response) => {
        if (response.status === 401 || response.status === 403) {
          $('connection').textContent = 'console restarted: reload the page (beyond loopback: ' +
            'the URL it printed at start)';
        }
      }, () => {});
      window.setTimeout(connect, 1000);
    };
    socket.onmessage = (event) => {
      const message = JSON.parse(event.data);
      if (message.type === 'layout') {
        if (!state.layout) {
          state.layout = message;
          buildPlots(message); buildBars(message); buildControls(message);
        }
      } else if (message.type === 'frame' && state.layout) {
        applyFrame(message);
      }
    };
  }
  connect();
  window.requestAnimationFrame(draw);
})();
