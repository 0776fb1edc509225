# sdfc tradeoff: PSNR against frame time. Redraw with: gnuplot pareto.gp > pareto.png
set terminal pngcairo noenhanced size 900,600 font 'sans,10'
$data << EOD
"draft (aa 1)" 202.186 22.655
"default (aa 1)" 313.540 30.580
"high (aa 2)" 1982.560 43.391
EOD
$front << EOD
202.186 22.655
313.540 30.580
1982.560 43.391
EOD
set title "hall.sdf, 480x270, GL renderer: error against time"
set xlabel 'median frame time (ms, wall clock)'
set ylabel 'PSNR against the reference at the same aa (dB, higher is closer)'
set grid
set key bottom right
set offsets graph 0.08, graph 0.2, graph 0.1, graph 0.1
plot $front using 1:2 with lines lw 2 lc rgb '#d62728' title 'Pareto front', \
     $data using 2:3 with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \
     $data using 2:3:1 with labels offset char 0.8,0.8 left notitle
