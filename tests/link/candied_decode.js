// Decodes a candump log (candump -L: "(time) iface ID#DATA") with the npm
// package candied and the DBC file alone, one JSON line per frame:
//   {"id": 768, "name": "RAPPORT_FRAME_START", "signals": {"Sequence": {"raw": 7, "value": 7}, ...}}
// A frame the DBC does not describe prints "name": null.
// Usage: node candied_decode.js NPM_PREFIX DBC_FILE LOG_FILE
'use strict';
const fs = require('fs');
const path = require('path');

const [prefix, dbcFile, logFile] = process.argv.slice(2);
const candied = require(path.join(prefix, 'node_modules', 'candied'));

const dbc = new candied.Dbc();
const database = dbc.load(fs.readFileSync(dbcFile, 'utf8'));
const can = new candied.Can();
can.database = database;

for (const line of fs.readFileSync(logFile, 'utf8').split('\n')) {
  if (!line.trim()) continue;
  const m = /^\(\d+\.\d+\)\s+\S+\s+([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)$/.exec(line.trim());
  if (!m) throw new Error('not a candump -L line: ' + line);
  const id = parseInt(m[1], 16);
  const data = [];
  for (let i = 0; i < m[2].length; i += 2) data.push(parseInt(m[2].substr(i, 2), 16));
  const message = can.decode(can.createFrame(id, data));
  const out = {id: id, name: message ? message.name : null, signals: {}};
  if (message) {
    for (const [name, s] of message.boundSignals) out.signals[name] = {raw: s.rawValue, value: s.value};
  }
  console.log(JSON.stringify(out));
}
