;; The scatterplots' point clouds, painted (report_page.cpp, the page script's
;; cloud()): every point of a sample blended, in sample order, into an 8-bit
;; premultiplied RGBA image of W x H device pixels (as a canvas keeps its pixels),
;; then turned in place into the straight RGBA an ImageData holds. WebAssembly because the page runs this once per chart,
;; cold: as JavaScript the loop ran at the interpreter's speed (60-130 ms a chart of
;; 20 000 points on the development machine); compiled at once by the browser's
;; baseline compiler it takes a few ms. compile_kernel.mjs turns this text into the
;; bytes the report carries.
;;
;; paint(n, W, H, xs, ys, steps, inc, lut, tab, dx, dy, cov, alpha, out); every
;; pointer a byte offset into the exported memory, which the page grows to fit:
;;   xs, ys  f32[n]  point centres in device pixels from the top left; NaN: not drawn
;;   steps   u8[n]   colour step (0-255) of each point
;;   inc     u8[n]   its shape: 0 excluded, 1 included
;;   lut     f32[768] the colour of each step: 256 reds, 256 greens, 256 blues (0-255)
;;   tab     i32[2][16][2] for shape s and sub-pixel position q = 4 * qy + qx of the
;;           centre (qx = floor(4 * fract(x))): first index and count of its mask's pixels
;;   dx, dy  i32[]   a mask pixel's offset from the centre's pixel
;;   cov     f32[]   its coverage (0-1)
;;   alpha   f32[2]  opacity of each shape
;;   out     u8[W*H*4] the image, straight r, g, b, a (cleared here)
;; Blending is source-over, as a canvas does, on premultiplied values rounded to
;; bytes: c = c_src * a + c * (1 - a), A = 255 * a + A * (1 - a), with a = coverage
;; * opacity.
(module
  (memory (export "memory") 1)
  ;; v rounded to a byte (0-255)
  (func $byte (param $v f32) (result i32)
    (i32.trunc_sat_f32_u (f32.min (f32.const 255) (f32.add (local.get $v) (f32.const 0.5)))))
  (func $min3 (param $v i32) (result i32)
    (select (local.get $v) (i32.const 3) (i32.lt_s (local.get $v) (i32.const 3))))
  (func (export "place")
    (param $n i32) (param $cx i32) (param $cy i32) (param $cv i32)
    (param $ax f64) (param $bx f64) (param $ay f64) (param $by f64)
    (param $W f64) (param $H f64) (param $margin f64) (param $xs i32) (param $ys i32)
    (local $i i32) (local $qx i32) (local $qy i32) (local $x f64) (local $y f64)
    (block $done
      (loop $each
        (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $qx (i32.load16_u (i32.add (local.get $cx) (i32.shl (local.get $i) (i32.const 1)))))
        (local.set $qy (i32.load16_u (i32.add (local.get $cy) (i32.shl (local.get $i) (i32.const 1)))))
        (local.set $x (f64.add (local.get $ax) (f64.mul (local.get $bx) (f64.convert_i32_u (local.get $qx)))))
        (local.set $y (f64.add (local.get $ay) (f64.mul (local.get $by) (f64.convert_i32_u (local.get $qy)))))
        (if (i32.or (i32.or (i32.eq (local.get $qx) (i32.const 65535)) (i32.eq (local.get $qy) (i32.const 65535)))
                    (i32.or (i32.eq (i32.load16_u (i32.add (local.get $cv) (i32.shl (local.get $i) (i32.const 1))))
                                    (i32.const 65535))
                            (i32.or (i32.or (f64.lt (local.get $x) (f64.neg (local.get $margin)))
                                            (f64.gt (local.get $x) (f64.add (local.get $W) (local.get $margin))))
                                    (i32.or (f64.lt (local.get $y) (f64.neg (local.get $margin)))
                                            (f64.gt (local.get $y) (f64.add (local.get $H) (local.get $margin)))))))
          (then (local.set $x (f64.const nan)) (local.set $y (f64.const nan))))
        (f32.store (i32.add (local.get $xs) (i32.shl (local.get $i) (i32.const 2))) (f32.demote_f64 (local.get $x)))
        (f32.store (i32.add (local.get $ys) (i32.shl (local.get $i) (i32.const 2))) (f32.demote_f64 (local.get $y)))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $each))))
  (func (export "steps")
    (param $n i32) (param $cv i32) (param $a f32) (param $b f32) (param $out i32)
    (local $i i32) (local $q i32)
    (block $done
      (loop $each
        (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $q (i32.load16_u (i32.add (local.get $cv) (i32.shl (local.get $i) (i32.const 1)))))
        (i32.store8 (i32.add (local.get $out) (local.get $i))
          (select (i32.const 0)
                  (call $byte (f32.max (f32.const 0) (f32.add (local.get $a) (f32.mul (local.get $b) (f32.convert_i32_u (local.get $q))))))
                  (i32.eq (local.get $q) (i32.const 65535))))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $each))))
  (func (export "paint")
    (param $n i32) (param $W i32) (param $H i32)
    (param $xs i32) (param $ys i32) (param $steps i32) (param $inc i32) (param $lut i32)
    (param $tab i32) (param $dx i32) (param $dy i32) (param $cov i32) (param $alpha i32)
    (param $out i32)
    (local $i i32) (local $X f32) (local $Y f32) (local $ix i32) (local $iy i32)
    (local $s i32) (local $q i32) (local $t i32) (local $end i32) (local $xx i32)
    (local $yy i32) (local $o i32) (local $st i32)
    (local $r f32) (local $g f32) (local $b f32) (local $a0 f32) (local $a f32) (local $k f32)
    (memory.fill (local.get $out) (i32.const 0)
                 (i32.shl (i32.mul (local.get $W) (local.get $H)) (i32.const 2)))
    (block $points_done
      (loop $points
        (br_if $points_done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $X (f32.load (i32.add (local.get $xs) (i32.shl (local.get $i) (i32.const 2)))))
        (local.set $Y (f32.load (i32.add (local.get $ys) (i32.shl (local.get $i) (i32.const 2)))))
        (if (i32.and (f32.eq (local.get $X) (local.get $X)) (f32.eq (local.get $Y) (local.get $Y)))
          (then
            (local.set $ix (i32.trunc_sat_f32_s (f32.floor (local.get $X))))
            (local.set $iy (i32.trunc_sat_f32_s (f32.floor (local.get $Y))))
            (local.set $q (i32.add
              (i32.shl (call $min3 (i32.trunc_sat_f32_s
                (f32.mul (f32.sub (local.get $Y) (f32.floor (local.get $Y))) (f32.const 4)))) (i32.const 2))
              (call $min3 (i32.trunc_sat_f32_s
                (f32.mul (f32.sub (local.get $X) (f32.floor (local.get $X))) (f32.const 4))))))
            (local.set $s (i32.load8_u (i32.add (local.get $inc) (local.get $i))))
            (local.set $t (i32.add (local.get $tab)
              (i32.shl (i32.add (i32.shl (local.get $s) (i32.const 4)) (local.get $q)) (i32.const 3))))
            (local.set $end (i32.add (i32.load (local.get $t)) (i32.load offset=4 (local.get $t))))
            (local.set $t (i32.load (local.get $t)))
            (local.set $st (i32.add (local.get $lut)
              (i32.shl (i32.load8_u (i32.add (local.get $steps) (local.get $i))) (i32.const 2))))
            (local.set $r (f32.load (local.get $st)))
            (local.set $g (f32.load offset=1024 (local.get $st)))
            (local.set $b (f32.load offset=2048 (local.get $st)))
            (local.set $a0 (f32.load (i32.add (local.get $alpha) (i32.shl (local.get $s) (i32.const 2)))))
            (block $mask_done
              (loop $mask
                (br_if $mask_done (i32.ge_u (local.get $t) (local.get $end)))
                (local.set $xx (i32.add (local.get $ix)
                  (i32.load (i32.add (local.get $dx) (i32.shl (local.get $t) (i32.const 2))))))
                (local.set $yy (i32.add (local.get $iy)
                  (i32.load (i32.add (local.get $dy) (i32.shl (local.get $t) (i32.const 2))))))
                ;; unsigned: a negative offset is out of the image too
                (if (i32.and (i32.lt_u (local.get $xx) (local.get $W)) (i32.lt_u (local.get $yy) (local.get $H)))
                  (then
                    (local.set $a (f32.mul (local.get $a0)
                      (f32.load (i32.add (local.get $cov) (i32.shl (local.get $t) (i32.const 2))))))
                    (local.set $k (f32.sub (f32.const 1) (local.get $a)))
                    (local.set $o (i32.add (local.get $out)
                      (i32.shl (i32.add (i32.mul (local.get $yy) (local.get $W)) (local.get $xx)) (i32.const 2))))
                    (i32.store8 (local.get $o) (call $byte (f32.add (f32.mul (local.get $r) (local.get $a))
                      (f32.mul (f32.convert_i32_u (i32.load8_u (local.get $o))) (local.get $k)))))
                    (i32.store8 offset=1 (local.get $o) (call $byte (f32.add (f32.mul (local.get $g) (local.get $a))
                      (f32.mul (f32.convert_i32_u (i32.load8_u offset=1 (local.get $o))) (local.get $k)))))
                    (i32.store8 offset=2 (local.get $o) (call $byte (f32.add (f32.mul (local.get $b) (local.get $a))
                      (f32.mul (f32.convert_i32_u (i32.load8_u offset=2 (local.get $o))) (local.get $k)))))
                    (i32.store8 offset=3 (local.get $o) (call $byte (f32.add (f32.mul (f32.const 255) (local.get $a))
                      (f32.mul (f32.convert_i32_u (i32.load8_u offset=3 (local.get $o))) (local.get $k)))))))
                (local.set $t (i32.add (local.get $t) (i32.const 1)))
                (br $mask)))))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $points)))
    ;; premultiplied to straight, in place
    (local.set $i (i32.const 0))
    (local.set $end (i32.mul (local.get $W) (local.get $H)))
    (block $out_done
      (loop $pixels
        (br_if $out_done (i32.ge_u (local.get $i) (local.get $end)))
        (local.set $o (i32.add (local.get $out) (i32.shl (local.get $i) (i32.const 2))))
        (local.set $a (f32.convert_i32_u (i32.load8_u offset=3 (local.get $o))))
        (if (f32.gt (local.get $a) (f32.const 0))
          (then
            (local.set $k (f32.div (f32.const 255) (local.get $a)))
            (i32.store8 (local.get $o)
              (call $byte (f32.mul (f32.convert_i32_u (i32.load8_u (local.get $o))) (local.get $k))))
            (i32.store8 offset=1 (local.get $o)
              (call $byte (f32.mul (f32.convert_i32_u (i32.load8_u offset=1 (local.get $o))) (local.get $k))))
            (i32.store8 offset=2 (local.get $o)
              (call $byte (f32.mul (f32.convert_i32_u (i32.load8_u offset=2 (local.get $o))) (local.get $k))))))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $pixels)))))
