// The end-to-end tests' helpers, each from the module of lib/ that holds it:
// - server.mjs: a static server for www/ or another root;
// - chromium.mjs: Chromium launched with this project's flags, pages that collect errors, the
//   widget page;
// - use-browser.mjs: the server and Chromium started and closed around a test file;
// - in-page.mjs: the widget page's helpers, and modules of lib/ imported by a page;
// - png.mjs: screenshots decoded and compared;
// - gltf.mjs and grid-glb.mjs: .glb files made in the test.
export { serve } from './lib/server.mjs';
export { CHROMIUM_ARGS, launch, openPage, widgetPage } from './lib/chromium.mjs';
export { useBrowser } from './lib/use-browser.mjs';
export { defineFromModule, widgetHelpers } from './lib/in-page.mjs';
export { decodePng, changedFraction } from './lib/png.mjs';
export { glb, pad4, octahedronGlb, gridGlb } from './lib/gltf.mjs';
