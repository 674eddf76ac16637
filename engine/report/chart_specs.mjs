// The report's charts, authored in Vega-Lite. compile_charts.mjs compiles them to Vega
// at build time (the page then needs neither the Vega-Lite library nor its compile,
// which were a third of the time to open a report); the page fills in what depends on
// the report (report_page.cpp's page script):
//   - "@name@" placeholders: a string that is exactly a placeholder becomes the value
//     (a number, an array, a string); a placeholder inside an expression (tooltip
//     titles) becomes the text of a string literal;
//   - the named datasets (`data: {name}`) get their rows as `values`.
// Bins, samples and boundaries come from C++; these only say how they are drawn.

// Histogram of the metric (Figures 7-9): every setup behind (light blue), per bin the
// included (green, left half) and excluded (red, right half) setups, and the limit and
// switch-over thresholds as labelled vertical lines.
// Datasets: bars {series, x0, x1, from, to, count}; lines {value, label, colour, ypix}.
const colours = {'all setups': '#a6cee3', included: '#2ca02c', excluded: '#d62728'};
export const histogram = {
  $schema: 'https://vega.github.io/schema/vega-lite/v5.json',
  width: '@width@',
  height: 280,
  params: [{name: 'x_domain', value: '@x_domain@'}, {name: 'y_domain', value: '@y_domain@'}],
  title: {text: '@title@', subtitle: '@subtitle@'},
  layer: [
    {data: {name: 'bars'}, mark: {type: 'bar'},
     encoding: {
       x: {field: 'x0', type: 'quantitative', title: '@metric@', scale: {domain: {expr: 'x_domain'}, nice: false, zero: false}},
       x2: {field: 'x1'},
       y: {field: 'count', type: 'quantitative', title: 'setups', stack: null, scale: {domain: {expr: 'y_domain'}, nice: true}},
       y2: {datum: 0},
       color: {field: 'series', type: 'nominal', title: null,
               scale: {domain: Object.keys(colours), range: Object.values(colours)}, legend: {orient: 'top-right'}},
       tooltip: [{field: 'series'}, {field: 'from', format: '.4g'}, {field: 'to', format: '.4g'}, {field: 'count'}]}},
    {data: {name: 'lines'}, mark: {type: 'rule', strokeWidth: 2},
     encoding: {x: {field: 'value', type: 'quantitative'}, color: {field: 'colour', type: 'nominal', scale: null},
                tooltip: [{field: 'label'}]}},
    // The labels twice: a white halo, then the text, so they read over the bars.
    ...[true, false].map((halo) => ({
      data: {name: 'lines'},
      mark: Object.assign({type: 'text', align: 'left', dx: 4, fontWeight: 'bold'},
                          halo ? {stroke: '#ffffff', strokeWidth: 4, strokeOpacity: 0.9} : {}),
      encoding: {x: {field: 'value', type: 'quantitative'}, y: {field: 'ypix', type: 'quantitative', scale: null},
                 text: {field: 'label'}, color: {field: 'colour', type: 'nominal', scale: null}}})),
  ],
};

// Scatterplot of a rule set's sample in one plane (Figures 5-6): points coloured by the
// metric, included circles and excluded crosses (the legend selects one), the
// requirements' boundaries in red with their labels; drag to pan, wheel to zoom.
// Datasets: points {x, y, v, setup}; boundaries {x, y, key, requirement}; labels
// {x, y, text} (placed by the page script, in data units).
export const scatter = {
  $schema: 'https://vega.github.io/schema/vega-lite/v5.json',
  width: 520,
  height: 400,
  params: [{name: 'x_domain', value: '@x_domain@'}, {name: 'y_domain', value: '@y_domain@'},
           {name: 'v_domain', value: '@v_domain@'}],
  title: {text: '@title@', subtitle: '@subtitle@'},
  layer: [
    {data: {name: 'points'},
     params: [{name: 'zoom', select: 'interval', bind: 'scales'},
              {name: 'pick', select: {type: 'point', fields: ['setup']}, bind: 'legend'}],
     // The tooltip is the point's datum, formatted by the page on hover (the page
     // script's pointTooltip): formatting three numbers for each of 20 000 points when
     // the chart is drawn was a tenth of its time.
     mark: {type: 'point', filled: true, opacity: 0.8, tooltip: {expr: 'datum'}},
     encoding: {
       x: {field: 'x', type: 'quantitative', title: '@x@', scale: {domain: {expr: 'x_domain'}, nice: false, zero: false}},
       y: {field: 'y', type: 'quantitative', title: '@y@', scale: {domain: {expr: 'y_domain'}, nice: false, zero: false}},
       color: {field: 'v', type: 'quantitative', title: '@metric@',
               scale: {scheme: 'viridis', domain: {expr: 'v_domain'}, clamp: true}, legend: {gradientLength: 260}},
       shape: {field: 'setup', type: 'nominal', title: null,
               scale: {domain: ['included', 'excluded'], range: ['circle', 'cross']}},
       size: {condition: {test: "datum.setup === 'excluded'", value: 22}, value: 12},
       opacity: {condition: {param: 'pick', value: 0.8}, value: 0.04}}},
    {data: {name: 'boundaries'}, mark: {type: 'line', color: '#e4002b', strokeWidth: 2.5, clip: true},
     encoding: {x: {field: 'x', type: 'quantitative'}, y: {field: 'y', type: 'quantitative'},
                detail: {field: 'key'}, order: {field: 'x'}, tooltip: [{field: 'requirement'}]}},
    // The label twice: a white halo, then the text, so it reads over the points.
    ...[true, false].map((halo) => ({
      data: {name: 'labels'},
      mark: Object.assign({type: 'text', color: '#e4002b', fontWeight: 'bold', baseline: 'middle', clip: true},
                          halo ? {stroke: '#ffffff', strokeWidth: 4, strokeOpacity: 0.9} : {}),
      encoding: {x: {field: 'x', type: 'quantitative'}, y: {field: 'y', type: 'quantitative'}, text: {field: 'text'}}})),
  ],
  // No per-point aria description: the canvas renderer does not use it, and
  // formatting it for 20 000 points costs more than drawing them.
  config: {aria: false},
};
