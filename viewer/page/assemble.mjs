// Build step of glovebake view (viewer/CMakeLists.txt): the page template with its style, its
// script and three.js put in, written as C++ string pieces that viewer/write_viewer.cpp writes
// around the file's config and data.
//
//   node assemble.mjs --page DIR --three DIR --out viewer_page.inc --depfile viewer_page.d
//
// three.js's ES modules (three, and the GLTFLoader, DRACOLoader and OrbitControls add-ons with
// what they import) become an import map of data: URLs, so a page opened from disk needs no
// server and no network. Relative imports inside three's files are rewritten to the map's
// names, and DRACOLoader's decoder URLs (`new URL(file, import.meta.url)`, which a data: URL
// cannot resolve) to the bare file names: the page gives it those files itself, from the map's
// module glovebake/draco-decoder (three's own copy of the Draco decoder for glTF, its WASM
// build). Nothing else in them changes.

import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';

function arg(name) {
  const i = process.argv.indexOf(name);
  if (i < 0 || i + 1 >= process.argv.length) {
    console.error(`assemble.mjs: ${name} is missing`);
    process.exit(2);
  }
  return resolve(process.argv[i + 1]);
}

const page_dir = arg('--page');
const three_dir = arg('--three');
const out = arg('--out');
const depfile = arg('--depfile');
const inputs = [];

function read(path) {
  inputs.push(path);
  return readFileSync(path, 'utf8');
}

function fail(what) {
  console.error(`assemble.mjs: ${what}`);
  process.exit(1);
}

// ---- three.js as an import map -------------------------------------------------------------

const kEntries = ['build/three.module.js', 'examples/jsm/loaders/GLTFLoader.js',
                  'examples/jsm/loaders/DRACOLoader.js', 'examples/jsm/controls/OrbitControls.js'];
const kDecoderUrl = /new URL\(\s*'([^']+)',\s*import\.meta\.url\s*\)\.toString\(\)/g;

/// The import map's name of one of three's files (relative to the package).
function module_name(file) {
  if (file === 'build/three.module.js') return 'three';
  if (file.startsWith('examples/jsm/')) return 'three/addons/' + file.slice('examples/jsm/'.length);
  return 'three/' + file;
}

// Static import / export ... from '...' statements, and bare `import '...'`.
const kImport = /(^|\n)(\s*(?:import|export)\b[^;'"]*?\bfrom\s*|\s*import\s*)(['"])([^'"]+)\3/g;

const modules = new Map();  // package-relative file -> source with its imports rewritten
const pending = [...kEntries];
while (pending.length) {
  const file = pending.pop();
  if (modules.has(file)) continue;
  let source = read(join(three_dir, file));
  if (file === 'examples/jsm/loaders/DRACOLoader.js') {
    source = source.replace(kDecoderUrl, (all, path) => `'${path.split('/').pop()}'`);
  }
  if (/\bimport\s*\(|import\.meta/.test(source)) fail(`${file}: dynamic import or import.meta`);
  const rewritten = source.replace(kImport, (all, start, head, quote, specifier) => {
    if (specifier === 'three') return all;
    if (!specifier.startsWith('.')) fail(`${file}: imports '${specifier}'`);
    const target = relative(three_dir, resolve(three_dir, dirname(file), specifier));
    pending.push(target);
    return `${start}${head}${quote}${module_name(target)}${quote}`;
  });
  modules.set(file, rewritten);
}
const imports = {};
for (const [file, source] of [...modules].sort()) {
  imports[module_name(file)] =
      'data:text/javascript;base64,' + Buffer.from(source, 'utf8').toString('base64');
}
// The Draco decoder (WASM and its wrapper), loaded by the page only for a Draco file.
const draco_dir = join(three_dir, 'examples/jsm/libs/draco/gltf');
const wasm_path = join(draco_dir, 'draco_decoder.wasm');
inputs.push(wasm_path);
const decoder = `export const wasm_wrapper = ${JSON.stringify(read(join(draco_dir, 'draco_wasm_wrapper.js')))};\n` +
                `export const wasm_base64 = "${readFileSync(wasm_path).toString('base64')}";\n`;
imports['glovebake/draco-decoder'] =
    'data:text/javascript;base64,' + Buffer.from(decoder, 'utf8').toString('base64');
const three_version = JSON.parse(read(join(three_dir, 'package.json'))).version;

// ---- the page ------------------------------------------------------------------------------

const css = read(join(page_dir, 'viewer.css'));
const js = read(join(page_dir, 'viewer.js'));
if (/<\/style/i.test(css)) fail('viewer.css: contains </style');
if (/<\/script|<!--/i.test(js)) fail('viewer.js: contains </script or <!--');
const parts = {
  VIEWER_CSS: css,
  VIEWER_JS: js,
  VIEWER_IMPORTMAP: `{"imports": ${JSON.stringify(imports, null, 1)}}`,
};
let page = read(join(page_dir, 'index.html')).replace(/@(VIEWER_[A-Z]+)@/g, (all, name) => {
  if (!(name in parts)) fail(`index.html: unknown placeholder ${all}`);
  return parts[name];
});
page = page.replace('<html lang="en">',
                    `<!-- three.js ${three_version} (npm package three, MIT licence, Copyright ` +
                    `2010-2025 three.js authors) is inside the import map below. -->\n` +
                    '<html lang="en">');

// glovebake view writes the config and the data between three pieces.
const pieces = page.split(/@GLOVEBAKE_CONFIG@|@GLOVEBAKE_GLB@/);
if (pieces.length !== 3 || page.indexOf('@GLOVEBAKE_CONFIG@') > page.indexOf('@GLOVEBAKE_GLB@')) {
  fail('index.html: needs @GLOVEBAKE_CONFIG@ then @GLOVEBAKE_GLB@, once each');
}

// ---- as C++ ----------------------------------------------------------------------------------

// Raw string literals of at most 60000 bytes each (compilers need only support 65536; GCC's
// -Wpedantic says so), cut between UTF-8 characters; char arrays, so their lengths are sizeof
// (a string_view of a literal counts its characters in constexpr evaluation, over GCC's limit).
const kDelimiter = 'glovebake_page';
let count = 0;
let arrays = '';
function literals(text) {
  const bytes = Buffer.from(text, 'utf8');
  const views = [];
  for (let start = 0; start < bytes.length;) {
    let end = Math.min(start + 60000, bytes.length);
    while (end < bytes.length && (bytes[end] & 0xc0) === 0x80) --end;
    const piece = bytes.subarray(start, end).toString('utf8');
    if (piece.includes(`)${kDelimiter}"`)) fail('the page contains the literal delimiter');
    const name = `kPiece${count++}`;
    arrays += `constexpr char ${name}[] = R"${kDelimiter}(${piece})${kDelimiter}";\n`;
    views.push(`{${name}, sizeof ${name} - 1}`);
    start = end;
  }
  return views.length ? views.join(',\n') : '{}';
}
const names = ['kPageHead', 'kPageMiddle', 'kPageTail'];
const views = names.map((name, i) => `constexpr std::string_view ${name}[] = {\n` +
                                      `${literals(pieces[i])}};\n`).join('');
writeFileSync(out,
              '// Generated by viewer/page/assemble.mjs from viewer/page and three.js ' +
              `${three_version}: do not edit.\n` + arrays + views +
              `constexpr std::string_view kThreeVersion = "${three_version}";\n`);
writeFileSync(depfile, `${out}: ${inputs.map((p) => p.replace(/ /g, '\\ ')).join(' ')}\n`);
