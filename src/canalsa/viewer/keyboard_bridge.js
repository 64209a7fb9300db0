if (!window.canalsaKeys) {
  window.canalsaKeys = true;
  const keys = %(keys)s;
  const padLabels = %(pad)s;
  const buttonLabels = %(buttons)s;
  const down = new Map();
  const byLabel = (label) => [...document.querySelectorAll('button')].find((b) => b.textContent.trim() === label);
  const nameOf = (ev) => (ev.key.length === 1 ? ev.key.toLowerCase() : ev.key);
  const typing = (t) => t && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.isContentEditable);
  const pointer = (button, type) =>
    button.dispatchEvent(new PointerEvent(type, {bubbles: true, button: 0, pointerId: 41, isPrimary: true}));
  window.addEventListener('keydown', (ev) => {
    const binding = keys[nameOf(ev)];
    if (!binding || typing(ev.target) || ev.ctrlKey || ev.altKey || ev.metaKey) return;
    ev.preventDefault(); ev.stopPropagation();
    if (down.has(nameOf(ev))) return;
    const button = byLabel(binding[1]);
    down.set(nameOf(ev), button);
    if (!button) return;
    if (binding[0] === 'hold') pointer(button, 'pointerdown'); else button.click();
  }, true);
  const release = (name) => {
    const button = down.get(name);
    down.delete(name);
    if (button && keys[name][0] === 'hold') pointer(button, 'pointerup');
  };
  window.addEventListener('keyup', (ev) => {
    if (!keys[nameOf(ev)]) return;
    ev.preventDefault(); ev.stopPropagation();
    release(nameOf(ev));
  }, true);
  window.addEventListener('blur', () => [...down.keys()].forEach(release));
  const layout = () => {
    for (const [labels, cls] of [[padLabels, '%(pad_class)s'], [buttonLabels, '%(buttons_class)s']]) {
      const button = byLabel(labels[0]);
      const box = button && button.parentElement && button.parentElement.parentElement;
      if (box && !box.classList.contains(cls)) box.classList.add(cls);
    }
  };
  new MutationObserver(layout).observe(document.body, {childList: true, subtree: true});
  layout();
  document.documentElement.dataset.canalsaKeys = 'ready';
}
