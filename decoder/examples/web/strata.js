// The wasm32 Strata decoder (decoder/examples/wasm/strata_wasm.c) as a streaming decoder for
// JavaScript: push the bytes as they arrive, get every level as soon as it is complete.
// Plain ES module, no dependencies; runs in browsers and in node.
//
//   const dec = await StrataStreamDecoder.load(fetch('strata_wasm.wasm'));   // or bytes
//   for await-free loop:  for (const level of dec.push(chunk)) draw(level);
//   dec.finish();        // throws if the stream ended before its finest level
//
// With dec.budget = N (work units, strata_decoder_step_budget), a large level is decoded in
// slices: push then also yields null after each slice, so a render loop can give the browser a
// frame (await one) before it asks for more. 0, the default: whole packets.
//
// A level's positions (Float32Array, 3 per vertex), parents (the same, each vertex's position in
// the level before: a geomorph blends from parents to positions) and indices (Uint32Array, 3 per
// triangle) are views into the module's memory, valid until the generator resumes: copy what
// you keep.

// strata_status values (common/include/strata/common.h).
export const STATUS = { OK: 0, NEED_INPUT: 1, LEVEL_READY: 2, END: 3, IN_PROGRESS: 4 };

// Word order of strata_wasm_stream_result (strata_wasm.c, ST_*).
const ST = { STATUS: 0, NEED: 1, CONSUMED: 2, BYTES_CONSUMED: 3, LEVEL: 4, LEVEL_COUNT: 5, VERTICES: 6,
  TRIANGLES: 7, FIRST_NEW_VERTEX: 8, HEADER_VERTICES: 9, HEADER_TRIANGLES: 10, POSITIONS: 11, INDICES: 12,
  WORKSPACE_BYTES: 13, STREAM_BYTES: 14, PARENTS: 15, WORDS: 16 };

export class StrataError extends Error {
  constructor(status, name, what) {
    super(`${what}: ${name} (${status})`);
    this.status = status;
    this.statusName = name;
  }
}

export class StrataStreamDecoder {
  // source: a WebAssembly.Module, an ArrayBuffer / typed array of the module, or a Response
  // (or a promise of one) from fetch.
  static async load(source, chunkCapacity = 64 * 1024) {
    source = await source;
    let instance;
    if (typeof Response !== 'undefined' && source instanceof Response) {
      if (!source.ok) throw new Error(`fetching the decoder: HTTP ${source.status}`);
      if (WebAssembly.instantiateStreaming && source.headers.get('Content-Type') === 'application/wasm')
        ({ instance } = await WebAssembly.instantiateStreaming(source, {}));
      else ({ instance } = await WebAssembly.instantiate(await source.arrayBuffer(), {}));
    } else if (source instanceof WebAssembly.Module) {
      instance = await WebAssembly.instantiate(source, {});
    } else {
      ({ instance } = await WebAssembly.instantiate(source, {}));
    }
    return new StrataStreamDecoder(instance.exports, chunkCapacity);
  }

  constructor(exports, chunkCapacity = 64 * 1024) {
    this.x = exports;
    if (this.x.strata_wasm_stream_result_words() !== ST.WORDS)
      throw new Error('strata_wasm: the stream result block has a different layout');
    this.capacity = chunkCapacity;
    this.buf = this.x.strata_wasm_stream_buffer(chunkCapacity);
    if (!this.buf) throw new Error('strata_wasm: out of memory for the staging buffer');
    this.head = new Uint8Array(0);  // bytes received before the header could be read
    this.header = null;             // { vertices, triangles, levels, workspaceBytes, streamBytes }
    this.received = 0;
    this.done = false;
    this.budget = 0;  // work units per step (0: a whole packet per step)
  }

  step() {
    return this.check(this.budget > 0 ? this.x.strata_wasm_stream_step_budget(this.budget) : this.x.strata_wasm_stream_step(),
      'decoding');
  }

  // Fresh views each time: memory.grow detaches the old buffer.
  words() { return new Uint32Array(this.x.memory.buffer, this.x.strata_wasm_stream_result(), ST.WORDS); }

  statusName(s) {
    const mem = new Uint8Array(this.x.memory.buffer);
    let p = this.x.strata_wasm_status_name(s), name = '';
    while (mem[p]) name += String.fromCharCode(mem[p++]);
    return name;
  }

  check(s, what) {
    if (s < 0) throw new StrataError(s, this.statusName(s), what);
    return s;
  }

  stage(bytes) {
    new Uint8Array(this.x.memory.buffer, this.buf, bytes.length).set(bytes);
  }

  // Feeds bytes; yields each level completed, in order. Runs lazily: the next packet is decoded
  // only when the consumer asks for the next level.
  *push(bytes) {
    if (this.done) return;
    this.received += bytes.length;
    if (!this.header) {
      const all = new Uint8Array(this.head.length + bytes.length);
      all.set(this.head);
      all.set(bytes, this.head.length);
      const n = Math.min(all.length, this.capacity);
      this.stage(all.subarray(0, n));
      const s = this.x.strata_wasm_stream_open(this.buf, n);
      if (s === STATUS.NEED_INPUT) { this.head = all; return; }
      this.check(s, 'reading the header');
      const w = this.words();
      this.header = { vertices: w[ST.HEADER_VERTICES], triangles: w[ST.HEADER_TRIANGLES],
        levels: w[ST.LEVEL_COUNT], workspaceBytes: w[ST.WORKSPACE_BYTES], streamBytes: w[ST.STREAM_BYTES] };
      this.head = null;
      bytes = all;  // the header's bytes are the stream's first: they are fed too
    }
    let off = 0, stalls = 0;
    for (;;) {
      let s = this.step();
      while (s === STATUS.LEVEL_READY || s === STATUS.IN_PROGRESS) {
        if (s === STATUS.IN_PROGRESS) {
          yield null;  // a slice of a packet: the consumer may take a frame
        } else {
          this.check(this.x.strata_wasm_stream_export(), 'exporting a level');
          yield this.level();
        }
        s = this.step();
      }
      if (s === STATUS.END) { this.done = true; return; }
      if (off >= bytes.length) return;
      const n = Math.min(this.capacity, bytes.length - off);
      this.stage(bytes.subarray(off, off + n));
      this.check(this.x.strata_wasm_stream_feed(this.buf, n), 'feeding');
      const used = this.words()[ST.CONSUMED];
      // 0: a complete packet waits for step. Twice in a row without a level: stuck.
      stalls = used === 0 ? stalls + 1 : 0;
      if (stalls > 2) throw new StrataError(0, 'stalled: feed took no byte twice with no level ready', 'feeding');
      off += used;
    }
  }

  level() {
    const w = this.words();
    const v = w[ST.VERTICES], t = w[ST.TRIANGLES];
    return {
      level: w[ST.LEVEL], levelCount: w[ST.LEVEL_COUNT], vertices: v, triangles: t,
      firstNewVertex: w[ST.FIRST_NEW_VERTEX], bytesConsumed: w[ST.BYTES_CONSUMED], bytesReceived: this.received,
      finest: w[ST.LEVEL] + 1 === w[ST.LEVEL_COUNT],
      positions: new Float32Array(this.x.memory.buffer, w[ST.POSITIONS], 3 * v),
      parents: new Float32Array(this.x.memory.buffer, w[ST.PARENTS], 3 * v),
      indices: new Uint32Array(this.x.memory.buffer, w[ST.INDICES], 3 * t),
    };
  }

  // The transfer is over: throws unless the finest level was decoded.
  finish() {
    if (!this.done) throw new StrataError(-10, 'STRATA_E_TRUNCATED', `the stream ended after ${this.received} bytes`);
  }
}
