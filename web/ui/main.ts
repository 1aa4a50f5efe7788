// App entry point: mounts the app shell.
const root = document.getElementById('app');
if (!root) throw new Error('index.html lacks #app');
const statusLine = document.createElement('p');
statusLine.className = 'status';
statusLine.textContent = 'Ready: drop a song anywhere on the page, or play the demo song.';
root.append(statusLine);
