// Read a .ktx2 file with npm's ktx-parse (vendored: tests/vendor/ktx-parse-2.0.0) and print
// what it found as JSON: the header, the key/value data, the data format descriptor's samples,
// and each level's bytes (base64). Used by tests/test_export_ktx2.py.
import { readFileSync } from 'node:fs';
import { read } from '../vendor/ktx-parse-2.0.0/index.mjs';

const container = read(new Uint8Array(readFileSync(process.argv[2])));
const dfd = container.dataFormatDescriptor[0];
console.log(JSON.stringify({
  vkFormat: container.vkFormat, typeSize: container.typeSize,
  pixelWidth: container.pixelWidth, pixelHeight: container.pixelHeight,
  pixelDepth: container.pixelDepth, layerCount: container.layerCount,
  faceCount: container.faceCount, supercompressionScheme: container.supercompressionScheme,
  keyValue: container.keyValue,
  dfd: { colorModel: dfd.colorModel, colorPrimaries: dfd.colorPrimaries,
         transferFunction: dfd.transferFunction, bytesPlane: dfd.bytesPlane,
         samples: dfd.samples.map((s) => ({ bitOffset: s.bitOffset, bitLength: s.bitLength,
                                            channelType: s.channelType })) },
  levels: container.levels.map((l) => ({
    uncompressedByteLength: l.uncompressedByteLength,
    data: Buffer.from(l.levelData.buffer, l.levelData.byteOffset, l.levelData.byteLength)
      .toString('base64') })),
}));
