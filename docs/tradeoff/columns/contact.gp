# sdfc tradeoff: the images and their differences, labelled. Redraw with: gnuplot contact.gp > contact.png
set terminal pngcairo noenhanced size 1920,644 font 'sans,9'
set multiplot
unset key
unset tics
unset border
set autoscale fix
set lmargin 0.5
set rmargin 0.5
set bmargin 0.2
set tmargin 3.4
set origin 0.0000,0.5000
set size ratio -1 0.2500,0.5000
set title 'reference (CPU, double, aa 2)'."\n".'99.00 dB, 1032.6 ms'
plot 'reference.png' binary filetype=png with rgbimage
set origin 0.2500,0.5000
set size ratio -1 0.2500,0.5000
set title 'against 2x stricter (aa 1), x4'
plot 'reference_diff.png' binary filetype=png with rgbimage
set origin 0.5000,0.5000
set size ratio -1 0.2500,0.5000
set title 'draft (aa 1)'."\n".'29.62 dB, 35.9 ms'
plot 'draft.png' binary filetype=png with rgbimage
set origin 0.7500,0.5000
set size ratio -1 0.2500,0.5000
set title 'difference x4, SSIM 0.8737'
plot 'diff_draft.png' binary filetype=png with rgbimage
set origin 0.0000,0.0000
set size ratio -1 0.2500,0.5000
set title 'default (aa 1)'."\n".'35.57 dB, 52.2 ms'
plot 'default.png' binary filetype=png with rgbimage
set origin 0.2500,0.0000
set size ratio -1 0.2500,0.5000
set title 'difference x4, SSIM 0.9651'
plot 'diff_default.png' binary filetype=png with rgbimage
set origin 0.5000,0.0000
set size ratio -1 0.2500,0.5000
set title 'high (aa 2)'."\n".'46.19 dB, 305.3 ms'
plot 'high.png' binary filetype=png with rgbimage
set origin 0.7500,0.0000
set size ratio -1 0.2500,0.5000
set title 'difference x4, SSIM 0.9970'
plot 'diff_high.png' binary filetype=png with rgbimage
unset multiplot
