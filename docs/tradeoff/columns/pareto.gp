# sdfc tradeoff: PSNR against frame time. Redraw with: gnuplot pareto.gp > pareto.png
set terminal pngcairo noenhanced size 900,600 font 'sans,10'
$data << EOD
"draft (aa 1)" 39.603 29.488
"default (aa 1)" 61.088 35.386
"high (aa 2)" 360.878 46.020
EOD
$front << EOD
39.603 29.488
61.088 35.386
360.878 46.020
EOD
set title "columns.sdf, 480x270, GL renderer: error against time"
set xlabel 'median frame time (ms, wall clock)'
set ylabel 'PSNR against the reference at the same aa (dB, higher is closer)'
set grid
set key bottom right
set offsets graph 0.08, graph 0.2, graph 0.1, graph 0.1
plot $front using 1:2 with lines lw 2 lc rgb '#d62728' title 'Pareto front', \
     $data using 2:3 with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \
     $data using 2:3:1 with labels offset char 0.8,0.8 left notitle
