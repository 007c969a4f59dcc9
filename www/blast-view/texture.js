// The model's base-colour images: the wasm module hands over the encoded bytes, the browser
// decodes them, and the view gets RGBA layers of one size. Done after every load, and again
// after a new GPU context (gpu.js), which holds no texture of its own.
import { message } from '../util.js';

export const TextureMixin = (Base) => class extends Base {
  /** Decodes the model's base-colour images (one per textured material), scales them to the
   *  one layer size the view asks for, and hands them over; problems → one text, or null. */
  async _applyTexture(view) {
    if (view.gpu_lost()) return null; // handed over when the view has a GPU context again
    const count = view.texture_count();
    const decoded = await Promise.all(Array.from({ length: count }, async (_, i) => {
      try {
        return await createImageBitmap(new Blob([view.texture_bytes(i)], { type: view.texture_mime(i) }));
      } catch (e) {
        return new Error(`image ${i + 1} of ${count} could not be decoded (${message(e)})`);
      }
    }));
    const bitmaps = decoded.filter((b) => !(b instanceof Error));
    const problems = decoded.filter((b) => b instanceof Error).map((e) => e.message);
    try {
      if (this._view !== view || view.gpu_lost()) return null;
      const [w, h] = view.texture_layer_size(bitmaps.flatMap((b) => [b.width, b.height]));
      const c = new OffscreenCanvas(w, h);
      const g = c.getContext('2d', { willReadFrequently: true });
      for (const [i, b] of decoded.entries()) {
        if (b instanceof Error) continue;
        g.clearRect(0, 0, w, h);
        g.drawImage(b, 0, 0, w, h);
        const img = g.getImageData(0, 0, w, h);
        if (this._view !== view || view.gpu_lost()) return null;
        if (!view.set_texture(i, w, h, new Uint8Array(img.data.buffer))) {
          problems.push(`image ${i + 1} of ${count} (${b.width}×${b.height}, as ${w}×${h}) is too large for this GPU`);
        }
      }
    } finally {
      for (const b of bitmaps) b.close();
    }
    if (problems.length === 0) return null;
    return `the model's texture ${problems.join('; ')}; ${problems.length === 1 ? 'its material is' : 'their materials are'} drawn without it`;
  }
};
