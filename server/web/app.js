// Flocke dashboard: the core. API calls, login, the hash router, the live WebSocket and
// the small DOM and formatting helpers the pages (fleet.js, brain.js, session.js, ab.js,
// jobs.js) share. No framework, no build step; everything hangs off window.Flocke.
'use strict';

window.flockeCharts = window.flockeCharts || {};

(function () {
  const F = (window.Flocke = window.Flocke || {});
  F.pages = F.pages || {};

  // ---------------------------------------------------------------- DOM helpers

  // el('a', {href: '#/x', class: 'id', text: 'x'}, child, ...). Attributes are set with
  // setAttribute except `class`, `text`, `on*` (listeners), `dataset`; never `style`.
  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    if (attrs) {
      for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null || v === false) continue;
        if (k === 'class') node.className = v;
        else if (k === 'text') node.textContent = v;
        else if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
        else if (k === 'style') throw new Error('inline style is not allowed (CSP)');
        else if (v === true) node.setAttribute(k, '');
        else node.setAttribute(k, String(v));
      }
    }
    append(node, children);
    return node;
  }
  function append(node, children) {
    for (const c of children.flat(Infinity)) {
      if (c === undefined || c === null || c === false) continue;
      node.appendChild(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return node;
  }
  const SVG_NS = 'http://www.w3.org/2000/svg';
  function svg(tag, attrs, ...children) {
    const node = document.createElementNS(SVG_NS, tag);
    if (attrs) {
      for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null) continue;
        if (k === 'text') node.textContent = v;
        else if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
        else node.setAttribute(k, String(v));
      }
    }
    append(node, children);
    return node;
  }
  function clear(node) {
    while (node.firstChild) node.removeChild(node.firstChild);
    return node;
  }

  // ---------------------------------------------------------------- numbers, times

  // protobuf's JSON: int64 as strings, NaN / Infinity as strings.
  function num(v) {
    if (typeof v === 'number') return v;
    if (typeof v === 'boolean') return v ? 1 : 0;
    if (v === 'NaN' || v === undefined || v === null || v === '') return NaN;
    if (v === 'Infinity') return Infinity;
    if (v === '-Infinity') return -Infinity;
    const n = Number(v);
    return n;
  }
  function fmt(v, digits) {
    const n = num(v);
    if (!Number.isFinite(n)) return Number.isNaN(n) ? '–' : (n > 0 ? '∞' : '−∞');
    if (digits === undefined) digits = 3;
    if (Number.isInteger(n) && Math.abs(n) >= 1000) return n.toLocaleString('en-US');
    return n.toFixed(digits);
  }
  function fmtInt(v) {
    const n = num(v);
    if (!Number.isFinite(n)) return '–';
    return Math.round(n).toLocaleString('en-US');
  }
  // A figure of unknown kind (summary JSON): integers grouped, others to 4 significant digits.
  function fmtAny(v) {
    if (v === null || v === undefined) return '–';
    if (typeof v === 'boolean') return v ? 'yes' : 'no';
    if (typeof v === 'number') {
      if (Number.isNaN(v)) return 'NaN';
      if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
      if (Number.isInteger(v)) return v.toLocaleString('en-US');
      return String(Number(v.toPrecision(4)));
    }
    if (typeof v === 'string') return v;
    return JSON.stringify(v);
  }
  function shortId(id) {
    return id ? String(id).slice(0, 12) : '';
  }
  function isNoId(id) {
    return id === undefined || id === null || id === '' || id === '0' || id === 0;
  }
  function bytes(v) {
    let n = num(v);
    if (!Number.isFinite(n)) return '–';
    const units = ['B', 'KiB', 'MiB', 'GiB', 'TiB'];
    let i = 0;
    while (n >= 1024 && i < units.length - 1) {
      n /= 1024;
      i++;
    }
    return (i === 0 ? String(n) : n.toFixed(n < 10 ? 2 : 1)) + ' ' + units[i];
  }
  function duration(seconds) {
    let s = num(seconds);
    if (!Number.isFinite(s)) return '–';
    if (s >= 0 && s < 0.95) return Math.round(s * 1000) + ' ms'; // a session at rate 0: not "0.0 s"
    if (s < 60) return s.toFixed(s < 10 ? 1 : 0) + ' s';
    const d = Math.floor(s / 86400);
    s -= d * 86400;
    const h = Math.floor(s / 3600);
    s -= h * 3600;
    const m = Math.floor(s / 60);
    s = Math.floor(s - m * 60);
    if (d > 0) return `${d} d ${h} h`;
    if (h > 0) return `${h} h ${m} min`;
    return `${m} min ${s} s`;
  }
  function relTime(ms) {
    const t = num(ms);
    if (!Number.isFinite(t) || t <= 0) return 'never';
    const diff = (Date.now() - t) / 1000;
    if (diff < -5) return 'in ' + duration(-diff);
    if (diff < 5) return 'just now';
    if (diff < 60) return Math.round(diff) + ' s ago';
    if (diff < 3600) return Math.round(diff / 60) + ' min ago';
    if (diff < 86400) return Math.round(diff / 3600) + ' h ago';
    return Math.round(diff / 86400) + ' d ago';
  }
  function absTime(ms) {
    const t = num(ms);
    if (!Number.isFinite(t) || t <= 0) return '–';
    const d = new Date(t);
    const p = (x) => String(x).padStart(2, '0');
    return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ${p(d.getHours())}:${p(d.getMinutes())}:${p(d.getSeconds())}`;
  }
  // A time element: relative text, the absolute time as its title.
  function timeEl(ms) {
    return el('span', {class: 'time', title: absTime(ms), 'data-ms': String(num(ms))}, relTime(ms));
  }
  // Refreshes every relative time under root (the fleet page calls it on a timer).
  function refreshTimes(root) {
    for (const node of root.querySelectorAll('span.time[data-ms]')) node.textContent = relTime(node.dataset.ms);
  }

  // ---------------------------------------------------------------- links, pills

  const enc = encodeURIComponent;
  function brainLink(name) {
    if (!name) return el('span', {class: 'muted', text: '–'});
    return el('a', {href: `#/brain/${enc(name)}`, text: name});
  }
  function versionLink(brain, id) {
    if (isNoId(id)) return el('span', {class: 'muted', text: '–'});
    const text = shortId(id);
    if (!brain) return el('code', {class: 'id', title: id, text});
    return el('a', {class: 'id', href: `#/brain/${enc(brain)}?v=${enc(id)}`, title: id, text});
  }
  function sessionLink(id, live) {
    if (isNoId(id)) return el('span', {class: 'muted', text: '–'});
    return el('a', {class: 'id', href: `#/${live ? 'live' : 'session'}/${enc(id)}`, text: '#' + id});
  }
  function pill(status) {
    const s = String(status || 'unknown');
    return el('span', {class: `pill pill-${s.replace(/[^a-z0-9_-]/gi, '')}`, text: s});
  }
  function dot(on, title) {
    return el('span', {class: `dot ${on ? 'dot-on' : 'dot-off'}`, title: title || (on ? 'online' : 'offline')});
  }

  // table(['a', 'b'], rows of arrays of cells); a cell is a Node, text, or {node|text, class}.
  function table(headers, rows, opts) {
    opts = opts || {};
    const thead = el('thead', null, el('tr', null, headers.map((h) => {
      if (h && typeof h === 'object' && !(h instanceof Node)) return el('th', {class: h.class, title: h.title}, h.text);
      return el('th', null, h);
    })));
    const tbody = el('tbody');
    for (const row of rows) {
      const tr = el('tr', row.attrs || null);
      const cells = Array.isArray(row) ? row : row.cells;
      for (const c of cells) {
        if (c && typeof c === 'object' && !(c instanceof Node) && !Array.isArray(c)) {
          tr.appendChild(el('td', {class: c.class, title: c.title, colspan: c.colspan}, c.node !== undefined ? c.node : c.text));
        } else {
          tr.appendChild(el('td', null, c));
        }
      }
      tbody.appendChild(tr);
    }
    if (rows.length === 0 && opts.empty) {
      tbody.appendChild(el('tr', {class: 'empty'}, el('td', {colspan: headers.length, text: opts.empty})));
    }
    return el('table', {class: 'table' + (opts.class ? ' ' + opts.class : '')}, thead, tbody);
  }
  function card(title, ...children) {
    const head = title ? el('div', {class: 'card-head'}, typeof title === 'string' ? el('h2', {text: title}) : title) : null;
    return el('section', {class: 'card'}, head, el('div', {class: 'card-body'}, children));
  }
  function errorBox(err) {
    return el('div', {class: 'error-box', role: 'alert'}, errorText(err));
  }
  function errorText(err) {
    if (!err) return 'Something went wrong.';
    if (typeof err === 'string') return err;
    return err.message || String(err);
  }
  function toast(text, kind) {
    const box = document.getElementById('toasts');
    if (!box) return;
    const t = el('div', {class: `toast toast-${kind || 'info'}`, role: kind === 'error' ? 'alert' : 'status'}, text);
    box.appendChild(t);
    setTimeout(() => t.remove(), kind === 'error' ? 8000 : 4000);
  }

  // ---------------------------------------------------------------- the API

  class ApiError extends Error {
    constructor(status, kind, message) {
      super(message);
      this.name = 'ApiError';
      this.status = status;
      this.kind = kind;
    }
  }

  const state = {me: null, csrf: null};

  async function request(method, path, body, opts) {
    opts = opts || {};
    const headers = {Accept: 'application/json'};
    const init = {method, headers, credentials: 'same-origin', cache: 'no-store', signal: opts.signal};
    if (method !== 'GET') {
      headers['Content-Type'] = 'application/json';
      if (state.csrf) headers['X-CSRF-Token'] = state.csrf;
      init.body = JSON.stringify(body === undefined ? {} : body);
    }
    let res;
    try {
      res = await fetch(path, init);
    } catch (e) {
      if (e && e.name === 'AbortError') throw e;
      throw new ApiError(0, 'network', 'The server cannot be reached (' + (e && e.message ? e.message : 'network error') + ').');
    }
    let data = null;
    const text = await res.text().catch(() => '');
    if (text) {
      try {
        data = JSON.parse(text);
      } catch (e) {
        data = null;
      }
    }
    if (!res.ok) {
      const er = data && data.error;
      const message = er && er.message ? er.message : `The server answered ${res.status} ${res.statusText || ''}`.trim() + '.';
      const err = new ApiError(res.status, er && er.kind ? er.kind : 'http', message);
      if (res.status === 401 && !opts.noAuthRedirect) onUnauthenticated();
      throw err;
    }
    if (data === null && text) throw new ApiError(res.status, 'bad_json', 'The server sent an answer that is not JSON.');
    return data || {};
  }
  const api = {
    get: (path, opts) => request('GET', path, undefined, opts),
    post: (path, body, opts) => request('POST', path, body, opts),
  };
  function isAbort(e) {
    return e && e.name === 'AbortError';
  }
  function isAdmin() {
    return !!(state.me && state.me.role === 'admin');
  }

  // ---------------------------------------------------------------- login

  function onUnauthenticated() {
    if (!state.me) return;
    state.me = null;
    state.csrf = null;
    live.closeAll();
    showLogin('Your session has ended; log in again.');
  }

  function showLogin(message) {
    stopPage();
    document.getElementById('topbar').hidden = true;
    const main = document.getElementById('main');
    clear(main);
    main.className = 'main main-login';
    // No name: were the form ever submitted natively, the token would not go with it.
    const token = el('input', {type: 'password', id: 'login-token', autocomplete: 'current-password', required: true, spellcheck: 'false', placeholder: '64 hex digits'});
    const status = el('div', {class: 'form-status', id: 'login-status'});
    if (message) status.appendChild(el('div', {class: 'error-box', text: message}));
    const button = el('button', {type: 'submit', class: 'btn btn-primary', id: 'login-submit'}, 'Log in');
    const form = el('form', {class: 'login-form', id: 'login-form', method: 'post', autocomplete: 'off'},
      el('input', {type: 'text', name: 'username', autocomplete: 'username', value: 'flocke', hidden: true, tabindex: -1, 'aria-hidden': 'true'}),
      el('h1', {text: 'Flocke'}),
      el('p', {class: 'muted', text: 'Robot brains, their versions and their sessions.'}),
      el('label', {for: 'login-token', text: 'Token'}), token, button, status);
    form.addEventListener('submit', async (ev) => {
      ev.preventDefault();
      clear(status);
      button.disabled = true;
      const value = token.value.trim();
      try {
        const me = await api.post('/api/v1/login', {token: value}, {noAuthRedirect: true});
        token.value = '';
        setMe(me);
        route();
      } catch (e) {
        token.value = '';
        status.appendChild(errorBox(e.status === 401 && !e.message ? 'That token is not known.' : e));
        button.disabled = false;
        token.focus();
      }
    });
    main.appendChild(form);
    main.dataset.page = 'login';
    main.dataset.loaded = 'true';
    token.focus();
  }

  function setMe(me) {
    state.me = {name: me.name, role: me.role};
    state.csrf = me.csrf;
    document.getElementById('topbar').hidden = false;
    const who = clear(document.getElementById('who'));
    who.appendChild(el('span', {class: 'who-name', text: me.name}));
    who.appendChild(el('span', {class: `role role-${me.role}`, text: me.role}));
  }

  async function logout() {
    try {
      await api.post('/api/v1/logout', {}, {noAuthRedirect: true});
    } catch (e) {
      if (e.status !== 401) toast(errorText(e), 'error');
    }
    state.me = null;
    state.csrf = null;
    live.closeAll();
    showLogin();
  }

  // ---------------------------------------------------------------- live WebSocket

  // One socket, opened while a page listens and closed when none does; reconnects with a
  // growing delay. Handlers get each parsed message.
  const live = {
    ws: null,
    handlers: new Set(),
    watched: new Map(), // session id -> count
    retry: 0,
    timer: null,
    subscribe(fn) {
      this.handlers.add(fn);
      this.ensure();
      return () => {
        this.handlers.delete(fn);
        this.maybeClose();
      };
    },
    watch(id) {
      id = String(id);
      this.watched.set(id, (this.watched.get(id) || 0) + 1);
      this.send({watch_session: id});
      return () => {
        const n = (this.watched.get(id) || 1) - 1;
        if (n <= 0) {
          this.watched.delete(id);
          this.send({unwatch_session: id});
        } else this.watched.set(id, n);
      };
    },
    send(msg) {
      if (this.ws && this.ws.readyState === WebSocket.OPEN) {
        try {
          this.ws.send(JSON.stringify(msg));
        } catch (e) {
          /* closed meanwhile: re-sent on reconnect */
        }
      }
    },
    ensure() {
      if (this.ws || this.timer || !state.me || this.handlers.size === 0) return;
      const url = (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/api/v1/live';
      let ws;
      try {
        ws = new WebSocket(url);
      } catch (e) {
        this.setState('off', 'live updates unavailable');
        return;
      }
      this.ws = ws;
      this.setState('connecting', 'connecting…');
      ws.onopen = () => {
        this.retry = 0;
        this.setState('on', 'live');
        for (const id of this.watched.keys()) this.send({watch_session: id});
        this.emit({_open: true});
      };
      ws.onmessage = (ev) => {
        let msg;
        try {
          msg = JSON.parse(ev.data);
        } catch (e) {
          return;
        }
        this.emit(msg);
      };
      ws.onerror = () => {
        /* onclose follows */
      };
      ws.onclose = () => {
        if (this.ws !== ws) return;
        this.ws = null;
        if (!state.me || this.handlers.size === 0) {
          this.setState('', '');
          return;
        }
        this.setState('off', 'live updates lost; reconnecting');
        const delay = Math.min(15000, 1000 * Math.pow(2, this.retry++));
        this.timer = setTimeout(() => {
          this.timer = null;
          this.ensure();
        }, delay);
      };
    },
    emit(msg) {
      for (const fn of Array.from(this.handlers)) {
        try {
          fn(msg);
        } catch (e) {
          toast('A live update could not be shown: ' + errorText(e), 'error');
        }
      }
    },
    maybeClose() {
      if (this.handlers.size > 0) return;
      // Closed a moment later, so that moving between two pages that both listen keeps it.
      setTimeout(() => {
        if (this.handlers.size === 0) this.closeAll();
      }, 300);
    },
    closeAll() {
      if (this.timer) clearTimeout(this.timer);
      this.timer = null;
      this.retry = 0;
      const ws = this.ws;
      this.ws = null;
      if (ws) {
        try {
          ws.close();
        } catch (e) {
          /* already closed */
        }
      }
      this.setState('', '');
    },
    setState(cls, title) {
      const s = document.getElementById('ws-state');
      if (!s) return;
      s.className = 'ws-state' + (cls ? ' ws-' + cls : '');
      s.title = title;
      s.textContent = cls === 'on' ? 'live' : cls === 'connecting' ? 'connecting' : cls === 'off' ? 'offline' : '';
    },
  };

  // Calls fn at most once per `ms`, the last call of a burst included.
  function throttle(fn, ms) {
    let last = 0;
    let timer = null;
    const wrapped = () => {
      const now = Date.now();
      const wait = last + ms - now;
      if (wait <= 0) {
        last = now;
        fn();
      } else if (!timer) {
        timer = setTimeout(() => {
          timer = null;
          last = Date.now();
          fn();
        }, wait);
      }
    };
    wrapped.cancel = () => {
      if (timer) clearTimeout(timer);
      timer = null;
    };
    return wrapped;
  }

  // ---------------------------------------------------------------- pages and router

  // What a page gets: its container, an abort signal for its fetches, cleanups run when
  // the page is left, and helpers that ignore answers arriving after that.
  class PageCtx {
    constructor(main, name) {
      this.main = main;
      this.name = name;
      this.ctrl = new AbortController();
      this.cleanups = [];
      this.alive = true;
    }
    get signal() {
      return this.ctrl.signal;
    }
    get(path) {
      return api.get(path, {signal: this.ctrl.signal});
    }
    post(path, body) {
      return api.post(path, body);
    }
    onCleanup(fn) {
      this.cleanups.push(fn);
    }
    interval(fn, ms) {
      const id = setInterval(() => {
        if (this.alive) fn();
      }, ms);
      this.onCleanup(() => clearInterval(id));
    }
    subscribe(fn) {
      this.onCleanup(live.subscribe((m) => {
        if (this.alive) fn(m);
      }));
    }
    watchSession(id) {
      this.onCleanup(live.watch(id));
    }
    loaded(page) {
      if (!this.alive) return;
      this.main.dataset.page = page || this.name;
      this.main.dataset.loaded = 'true';
    }
    stop() {
      this.alive = false;
      this.ctrl.abort();
      for (const fn of this.cleanups.splice(0).reverse()) {
        try {
          fn();
        } catch (e) {
          /* a cleanup that fails must not keep the next page from showing */
        }
      }
    }
  }

  let current = null;
  function stopPage() {
    if (current) current.stop();
    current = null;
    if (F.charts) F.charts.destroyAll();
  }

  // '#/brain/rex?v=abc' -> {page: 'brain', args: ['rex'], query: {v: 'abc'}}
  function parseHash() {
    let h = location.hash.replace(/^#\/?/, '');
    let query = {};
    const q = h.indexOf('?');
    if (q >= 0) {
      query = Object.fromEntries(new URLSearchParams(h.slice(q + 1)));
      h = h.slice(0, q);
    }
    const parts = h.split('/').filter((p) => p !== '').map((p) => {
      try {
        return decodeURIComponent(p);
      } catch (e) {
        return p;
      }
    });
    return {page: parts[0] || 'fleet', args: parts.slice(1), query};
  }

  function route() {
    if (!state.me) return;
    stopPage();
    const {page, args, query} = parseHash();
    const main = document.getElementById('main');
    clear(main);
    main.className = 'main';
    delete main.dataset.page;
    delete main.dataset.loaded;
    for (const a of document.querySelectorAll('#nav a')) {
      const n = a.dataset.nav;
      const on = n === page || (n === 'brains' && (page === 'brain' || page === 'ab')) ||
        (n === 'fleet' && (page === 'session' || page === 'live'));
      a.classList.toggle('active', on);
    }
    const handler = F.pages[page];
    const ctx = new PageCtx(main, page);
    current = ctx;
    if (!handler) {
      main.appendChild(errorBox(`There is no page "${page}". Try the fleet.`));
      ctx.loaded('notfound');
      return;
    }
    main.appendChild(el('div', {class: 'loading', text: 'Loading…'}));
    Promise.resolve()
      .then(() => handler(ctx, args, query))
      .catch((e) => {
        if (isAbort(e) || !ctx.alive) return;
        clear(main);
        main.appendChild(el('div', {class: 'page-head'}, el('h1', {text: pageTitle(page, args)})));
        main.appendChild(errorBox(e));
        ctx.loaded(page);
      });
  }
  function pageTitle(page, args) {
    const t = {fleet: 'Fleet', brains: 'Brains', brain: 'Brain', session: 'Session', live: 'Live session', ab: 'A/B', jobs: 'Jobs'}[page] || page;
    return args && args[0] ? `${t} ${args[0]}` : t;
  }

  // Replaces the page's loading text with its content.
  function render(ctx, ...children) {
    if (!ctx.alive) return;
    clear(ctx.main);
    append(ctx.main, children);
  }

  async function boot() {
    document.getElementById('logout').addEventListener('click', logout);
    window.addEventListener('hashchange', route);
    try {
      // 200 either way (a 401 would be a console error on every first visit).
      const me = await api.get('/api/v1/me', {noAuthRedirect: true});
      if (!me.logged_in) return showLogin('');
      setMe(me);
      route();
    } catch (e) {
      showLogin(e.status === 401 ? '' : errorText(e));
    }
  }

  // A last net: nothing reaches the console as an uncaught error; the person sees a toast.
  window.addEventListener('unhandledrejection', (ev) => {
    ev.preventDefault();
    if (!isAbort(ev.reason)) toast(errorText(ev.reason), 'error');
  });

  Object.assign(F, {
    el, svg, clear, append, num, fmt, fmtInt, fmtAny, shortId, isNoId, bytes, duration, relTime, absTime,
    timeEl, refreshTimes, brainLink, versionLink, sessionLink, pill, dot, table, card, errorBox, errorText,
    toast, api, ApiError, isAbort, isAdmin, state, live, throttle, render, route, enc,
  });

  // The page scripts (deferred, after this one) register before DOMContentLoaded.
  if (document.readyState === 'complete') boot();
  else document.addEventListener('DOMContentLoaded', boot);
})();
