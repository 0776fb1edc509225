# sdfc tradeoff: PSNR against frame time and against evaluations per pixel. Redraw with: gnuplot pareto.gp > pareto.png
set terminal pngcairo noenhanced size 1500,600 font 'sans,10'
$data << EOD
"draft (aa 1)" 173.330 170.216 180.644 23.499 45.682
"default (aa 1)" 259.110 257.591 263.739 30.947 68.136
"high (aa 2)" 1479.747 1478.561 1489.022 43.657 415.011
EOD
$front << EOD
173.330 23.499
259.110 30.947

1479.747 43.657

EOD
$evals << EOD
45.682 23.499
68.136 30.947

415.011 43.657

EOD
set multiplot layout 1,2 title 'hall.sdf, 480x270, GL renderer'
set ylabel 'PSNR against the reference at the same aa (dB, higher is closer)'
set grid
set key bottom right
set offsets graph 0.08, graph 0.2, graph 0.1, graph 0.1
set title 'error against time (bars: fastest to slowest draw)'
set xlabel 'median frame time (ms, wall clock)'
plot $front using 1:2 with linespoints lw 2 pt 6 ps 2.4 lc rgb '#d62728' title 'Pareto front (per aa)', \
     $data using 2:5:3:4 with xerrorbars pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \
     $data using 2:5:1 with labels offset char 0.8,0.8 left notitle
set title 'error against field evaluations'
set xlabel 'field evaluations per pixel'
plot $evals using 1:2 with linespoints lw 2 pt 6 ps 2.4 lc rgb '#d62728' title 'Pareto front (per aa)', \
     $data using 6:5 with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \
     $data using 6:5:1 with labels offset char 0.8,0.8 left notitle
unset multiplot
