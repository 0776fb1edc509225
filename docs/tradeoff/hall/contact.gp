# sdfc tradeoff: the images, labelled. Redraw with: gnuplot contact.gp > contact.png
set terminal pngcairo noenhanced size 1920,322 font 'sans,9'
set multiplot
unset key
unset tics
unset border
set autoscale fix
set lmargin 0.5
set rmargin 0.5
set bmargin 0.2
set tmargin 3.4
set origin 0.0000,0.0000
set size ratio -1 0.2500,1.0000
set title "reference (CPU, double, aa 2)"."\n"."99.00 dB, 7377.3 ms"
plot "reference.png" binary filetype=png with rgbimage
set origin 0.2500,0.0000
set size ratio -1 0.2500,1.0000
set title "draft (aa 1)"."\n"."22.65 dB, 202.2 ms"
plot "draft.png" binary filetype=png with rgbimage
set origin 0.5000,0.0000
set size ratio -1 0.2500,1.0000
set title "default (aa 1)"."\n"."30.58 dB, 313.5 ms"
plot "default.png" binary filetype=png with rgbimage
set origin 0.7500,0.0000
set size ratio -1 0.2500,1.0000
set title "high (aa 2)"."\n"."43.39 dB, 1982.6 ms"
plot "high.png" binary filetype=png with rgbimage
unset multiplot
