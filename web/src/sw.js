// The service worker: the page's files are cached when it is first loaded, and served
// from the cache from then on, so the playground opens and runs offline. The build writes
// a hash of the files into the cache's name, so a new build replaces the old cache.
const CACHE = 'rlscript-playground-__BUILD__';
const FILES = ['./', 'index.html', 'main.js', 'worker.js', 'style.css', 'rlscript.wasm'];

self.addEventListener('install', (event) => {
  event.waitUntil(caches.open(CACHE).then((cache) => cache.addAll(FILES)).then(() => self.skipWaiting()));
});

self.addEventListener('activate', (event) => {
  const old = (keys) => keys.filter((k) => k.startsWith('rlscript-playground-') && k !== CACHE);
  event.waitUntil(
    caches.keys().then((keys) => Promise.all(old(keys).map((k) => caches.delete(k)))).then(() => self.clients.claim()),
  );
});

self.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(caches.match(request, { ignoreSearch: true }).then((hit) => hit ?? fetch(request)));
});
