// Jobs (#/jobs): training jobs with live progress from the socket's job messages; for
// admins a submit form and a Cancel button on queued and running jobs.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, card, enc, num, fmt, fmtInt, isNoId} = F;

  const ACTIVE = new Set(['queued', 'running']);

  function parseSpec(text) {
    try {
      const o = JSON.parse(text || '{}');
      return o && typeof o === 'object' ? o : {};
    } catch (e) {
      return {};
    }
  }

  function progressBar(p) {
    const fill = el('span', {class: 'progress-fill'});
    const v = Math.max(0, Math.min(1, num(p) || 0));
    fill.style.width = `${(v * 100).toFixed(1)}%`;
    return el('div', {class: 'progress', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 100, 'aria-valuenow': Math.round(v * 100)},
      fill, el('span', {class: 'progress-text', text: `${(v * 100).toFixed(v > 0 && v < 0.1 ? 1 : 0)}%`}));
  }

  F.pages.jobs = async function (ctx) {
    const tableBox = el('div', {class: 'table-wrap', id: 'jobs-table'});
    const formBox = el('div');
    const stamp = el('span', {class: 'muted small'});
    const rows = new Map(); // job id -> {tr, status}
    let brains = [];

    function cancelButton(job) {
      if (!F.isAdmin() || !ACTIVE.has(job.status)) return null;
      return el('button', {type: 'button', class: 'btn btn-small btn-danger', 'data-cancel': job.id, text: 'Cancel', onclick: async (ev) => {
        const b = ev.currentTarget;
        b.disabled = true;
        try {
          const j = await F.api.post(`/api/v1/jobs/${enc(job.id)}/cancel`, {});
          F.toast(`Job ${job.id}: ${j.status || 'cancel asked'}.`, 'ok');
          reload();
        } catch (e) {
          F.toast(`Job ${job.id}: ${e.message}`, 'error');
          b.disabled = false;
        }
      }});
    }

    function jobRow(j) {
      const spec = parseSpec(j.spec_json);
      const specText = [spec.scene || 'flat', spec.steps !== undefined ? `${fmtInt(spec.steps)} steps` : null,
        spec.seed !== undefined ? `seed ${spec.seed}` : null, spec.fresh ? 'fresh' : null,
        spec.course && spec.course !== 'seeded' ? spec.course : null,
        Array.isArray(spec.without) && spec.without.length ? `without ${spec.without.join(', ')}` : null].filter(Boolean).join(' · ');
      const progressCell = el('td', {class: 'progress-cell'}, progressBar(j.progress), el('div', {class: 'job-live muted small'}));
      const statusCell = el('td', null, F.pill(j.status));
      const cancelCell = el('td', {class: 'actions-cell'}, cancelButton(j));
      const tr = el('tr', {'data-job': j.id, 'data-status': j.status},
        el('td', null, el('span', {class: 'mono', text: `#${j.id}`})),
        el('td', null, F.brainLink(j.brain)),
        statusCell,
        progressCell,
        el('td', {class: 'small', text: specText}),
        el('td', null, isNoId(j.base_version) ? el('span', {class: 'muted', text: spec.fresh ? 'fresh' : '–'}) : F.versionLink(j.brain, j.base_version)),
        el('td', null, F.versionLink(j.brain, j.result_version)),
        el('td', null, F.sessionLink(j.session_id, j.status === 'running')),
        el('td', null, F.timeEl(j.created_unix_ms)),
        el('td', {class: 'error-cell', title: j.error || ''}, j.error ? el('span', {class: 'error-text', text: j.error}) : ''),
        cancelCell);
      rows.set(String(j.id), {tr, status: j.status, progressCell, statusCell, cancelCell, job: j});
      return tr;
    }

    async function reload() {
      try {
        const list = await ctx.get('/api/v1/jobs');
        if (!ctx.alive) return;
        rows.clear();
        const jobs = (list.jobs || []).slice().sort((a, b) => num(b.id) - num(a.id));
        const t = el('table', {class: 'table jobs'},
          el('thead', null, el('tr', null, ['Job', 'Brain', 'Status', 'Progress', 'Spec', 'Base', 'Result', 'Session', 'Created', 'Error', '']
            .map((h) => el('th', {text: h})))),
          el('tbody', null, jobs.length ? jobs.map(jobRow) : el('tr', {class: 'empty'}, el('td', {colspan: 11, text: 'No job yet.'}))));
        F.clear(tableBox).appendChild(t);
        stamp.textContent = 'updated ' + new Date().toLocaleTimeString();
      } catch (e) {
        if (F.isAbort(e) || !ctx.alive) return;
        F.clear(tableBox).appendChild(F.errorBox(e));
      }
    }
    const reloadSoon = F.throttle(() => {
      if (ctx.alive) reload();
    }, 1000);
    ctx.onCleanup(() => reloadSoon.cancel());

    function onProgress(p) {
      const r = rows.get(String(p.job_id));
      if (!r) {
        reloadSoon();
        return;
      }
      F.clear(r.progressCell).appendChild(progressBar(p.progress));
      const live = [];
      if (num(p.steps) > 0) live.push(`${fmtInt(p.step)} / ${fmtInt(p.steps)} steps`);
      live.push(`${fmt(p.distance_m, 2)} m`, `${fmtInt(p.falls)} falls`, `competence ${fmt(p.competence, 3)}`, `CPG ${fmt(p.cpg_weight, 3)}`);
      r.progressCell.appendChild(el('div', {class: 'job-live muted small', text: live.join(' · ')}));
      if (p.status && p.status !== r.status) {
        r.status = p.status;
        r.tr.dataset.status = p.status;
        F.clear(r.statusCell).appendChild(F.pill(p.status));
        r.job.status = p.status;
        F.append(F.clear(r.cancelCell), [cancelButton(r.job)]);
        if (!ACTIVE.has(p.status) || p.status === 'running') reloadSoon(); // result version, session, error
      }
    }

    function submitForm() {
      if (!F.isAdmin()) return null;
      const brainSel = el('select', {id: 'job-brain', required: true}, brains.map((b) => el('option', {value: b.name, text: b.name})));
      const withHead = brains.find((b) => b.head && b.head.id);
      if (withHead) brainSel.value = withHead.name;
      const scene = el('select', {id: 'job-scene'}, ['flat', 'wall', 'light', 'ball'].map((s) => el('option', {value: s, text: s})));
      const steps = el('input', {id: 'job-steps', type: 'number', min: 1, step: 1, value: 2000, required: true});
      const seed = el('input', {id: 'job-seed', type: 'number', min: 0, step: 1, value: 1, required: true});
      const fresh = el('input', {id: 'job-fresh', type: 'checkbox'});
      const status = el('div', {class: 'form-status'});
      const btn = el('button', {type: 'submit', class: 'btn btn-primary', text: 'Submit job'});
      const form = el('form', {class: 'form form-row', id: 'job-form'},
        el('label', null, 'Brain', brainSel),
        el('label', null, 'Scene', scene),
        el('label', null, 'Steps', steps),
        el('label', null, 'Seed', seed),
        el('label', {class: 'check'}, fresh, ' fresh brain'),
        btn, status);
      if (brains.length === 0) {
        btn.disabled = true;
        status.appendChild(el('span', {class: 'muted', text: 'No brain to train yet.'}));
      }
      form.addEventListener('submit', async (ev) => {
        ev.preventDefault();
        F.clear(status);
        const stepsN = Math.floor(num(steps.value));
        const seedN = Math.floor(num(seed.value));
        if (!(stepsN > 0)) {
          status.appendChild(F.errorBox('Steps must be a whole number above 0.'));
          return;
        }
        if (!(seedN >= 0)) {
          status.appendChild(F.errorBox('The seed must be a whole number, 0 or more.'));
          return;
        }
        btn.disabled = true;
        try {
          const j = await F.api.post('/api/v1/jobs', {brain: brainSel.value, scene: scene.value, steps: String(stepsN), seed: String(seedN), fresh: fresh.checked});
          status.appendChild(el('div', {class: 'ok-box', text: `Job #${j.id} ${j.status || 'submitted'}.`}));
          reload();
        } catch (e) {
          status.appendChild(F.errorBox(e));
        }
        btn.disabled = false;
      });
      return card('Submit a training job', form);
    }

    F.render(ctx, el('div', {class: 'page-head'}, el('h1', {text: 'Jobs'}), stamp), formBox, card(null, tableBox));
    const loads = [reload()];
    if (F.isAdmin()) {
      loads.push(ctx.get('/api/v1/brains').then((l) => {
        brains = (l.brains || []).slice().sort((a, b) => a.name.localeCompare(b.name));
      }).catch((e) => {
        if (!F.isAbort(e)) formBox.appendChild(F.errorBox(e));
      }));
    }
    await Promise.all(loads);
    if (!ctx.alive) return;
    const f = submitForm();
    if (f) formBox.appendChild(f);
    ctx.subscribe((msg) => {
      if (msg.job) onProgress(msg.job);
    });
    ctx.interval(() => F.refreshTimes(ctx.main), 5000);
    ctx.loaded('jobs');
  };
})();
