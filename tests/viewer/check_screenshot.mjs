// Checks a screenshot of the viewer showing the Cornell box from its camera: not black, the red
// wall on the left, the green wall on the right. Prints the mean colours; exits 1 on a failure.
// With a second screenshot of the same view at an exposure DARKER_STOPS lower, checks that it is
// darker by about that much (in linear light, on the lit walls).
// usage: node check_screenshot.mjs SHOT.png [DARKER.png DARKER_STOPS]
import { readFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';

// 8-bit RGB or RGBA, not interlaced: what Chromium writes.
function decodePng(bytes) {
  let offset = 8;
  let width = 0, height = 0, channels = 0;
  const data = [];
  while (offset < bytes.length) {
    const length = bytes.readUInt32BE(offset);
    const type = bytes.toString('latin1', offset + 4, offset + 8);
    const body = bytes.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      const [depth, colourType, interlace] = [body[8], body[9], body[12]];
      channels = { 2: 3, 6: 4 }[colourType];
      if (depth !== 8 || !channels || interlace !== 0) throw new Error('not 8-bit RGB(A), progressive');
    } else if (type === 'IDAT') {
      data.push(body);
    }
    offset += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(data));
  const stride = width * channels;
  const pixels = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    for (let x = 0; x < stride; ++x) {
      const value = raw[y * (stride + 1) + 1 + x];
      const left = x >= channels ? pixels[y * stride + x - channels] : 0;
      const up = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const upLeft = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      const paeth = () => {
        const p = left + up - upLeft;
        const [a, b, c] = [Math.abs(p - left), Math.abs(p - up), Math.abs(p - upLeft)];
        return a <= b && a <= c ? left : b <= c ? up : upLeft;
      };
      const predicted = [0, left, up, (left + up) >> 1, 0][filter] ?? 0;
      pixels[y * stride + x] = (value + (filter === 4 ? paeth() : predicted)) & 0xff;
    }
  }
  return { width, height, channels, pixels };
}

// The mean colour of the box [x0, x1) x [y0, y1), in fractions of the picture.
function mean({ width, height, channels, pixels }, x0, x1, y0, y1) {
  const sum = [0, 0, 0];
  let count = 0;
  for (let y = Math.floor(y0 * height); y < y1 * height; ++y) {
    for (let x = Math.floor(x0 * width); x < x1 * width; ++x) {
      for (let c = 0; c < 3; ++c) sum[c] += pixels[(y * width + x) * channels + c];
      ++count;
    }
  }
  return sum.map((s) => s / count);
}

const image = decodePng(readFileSync(process.argv[2]));
const whole = mean(image, 0, 1, 0, 1);
const left = mean(image, 0.04, 0.18, 0.3, 0.7);
const right = mean(image, 0.82, 0.96, 0.3, 0.7);
const show = (c) => c.map((v) => v.toFixed(0)).join(',');
console.log(`${image.width}x${image.height}: mean ${show(whole)}, left wall ${show(left)}, right wall ${show(right)}`);
const failures = [];
if (Math.max(...whole) < 40) failures.push('the picture is black');
if (!(left[0] > 100 && left[0] > 2 * left[1] && left[0] > 2 * left[2])) failures.push('the left wall is not red');
if (!(right[1] > 100 && right[1] > 1.2 * right[0] && right[1] > 2 * right[2])) failures.push('the right wall is not green');
if (process.argv[3]) {
  // sRGB to linear, on the mean of the walls' red and green.
  const linear = (v) => { const c = v / 255; return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4; };
  const darker = decodePng(readFileSync(process.argv[3]));
  const lit = (image) => linear(mean(image, 0.04, 0.18, 0.3, 0.7)[0]) + linear(mean(image, 0.82, 0.96, 0.3, 0.7)[1]);
  const ratio = lit(image) / lit(darker);
  const expected = 2 ** Number(process.argv[4]);
  console.log(`exposure: ${ratio.toFixed(2)} times darker at ${process.argv[4]} stops less (${expected})`);
  if (!(ratio > 0.8 * expected && ratio < 1.25 * expected)) failures.push('the exposure slider does not scale the light');
}
for (const f of failures) console.log(`FAIL: ${f}`);
process.exit(failures.length ? 1 : 0);
