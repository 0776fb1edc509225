# sdfc tradeoff: PSNR against frame time and against evaluations per pixel. Redraw with: gnuplot pareto.gp > pareto.png
set terminal pngcairo noenhanced size 1500,600 font 'sans,10'
$data << EOD
"draft (aa 1)" 35.928 35.856 41.963 29.616 29.570
"default (aa 1)" 52.201 52.075 52.794 35.572 46.009
"high (aa 2)" 305.280 303.855 307.113 46.191 292.312
EOD
$front << EOD
35.928 29.616
52.201 35.572

305.280 46.191

EOD
$evals << EOD
29.570 29.616
46.009 35.572

292.312 46.191

EOD
set multiplot layout 1,2 title 'columns.sdf, 480x270, GL renderer'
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
