// SPDX-License-Identifier: MIT
// The report page's script, first part: the legend, the map, the charts against time and the residual
// histograms from the page's JSON (element #report-data, written by page_data.cpp); its helpers are
// handed to report_panels.js (window.canyonReport), which draws the rest, starts the drawing and marks
// the body data-report-ready.
(function(){
'use strict';
var D=JSON.parse(document.getElementById('report-data').textContent);
var NS='http://www.w3.org/2000/svg';
var visible={};
var i;
for(i=0;i<D.methods.length;i++) visible[D.methods[i].name]=true;
if(D.truth) visible.truth=true;
function el(tag,attrs,parent,text){
  var e=document.createElementNS(NS,tag);
  for(var k in attrs) if(Object.prototype.hasOwnProperty.call(attrs,k)) e.setAttribute(k,String(attrs[k]));
  if(text!==undefined) e.textContent=text;
  if(parent) parent.appendChild(e);
  return e;
}
function clear(node){ while(node.firstChild) node.removeChild(node.firstChild); }
function fin(v){ return v!==null && v!==undefined && isFinite(v); }
function niceStep(span,n){
  if(!(span>0)) return 1;
  var raw=span/n, p=Math.pow(10,Math.floor(Math.log10(raw))), m=[1,2,2.5,5,10];
  for(var j=0;j<m.length;j++) if(m[j]*p>=raw) return m[j]*p;
  return 10*p;
}
function nearest(ts,t){  // index of the epoch nearest to t in the ascending times ts, -1 if none
  var lo=0,hi=ts.length-1;
  if(hi<0) return -1;
  while(hi-lo>1){ var mid=(lo+hi)>>1; if(ts[mid]<t) lo=mid; else hi=mid; }
  return Math.abs(ts[lo]-t)<=Math.abs(ts[hi]-t)?lo:hi;
}
function fmt(v,step){
  var d=0;  // as many decimals as the step needs (2.5 -> 1, 0.25 -> 2)
  while(d<6 && Math.abs(Math.round(step*Math.pow(10,d))-step*Math.pow(10,d))>1e-6*step*Math.pow(10,d)) d++;
  return v.toFixed(d);
}
// ---- legend ---------------------------------------------------------------------------------
var legend=document.getElementById('legend');
function legendItem(name,colour){
  var lab=document.createElement('label');
  lab.setAttribute('data-method',name);
  var cb=document.createElement('input'); cb.type='checkbox'; cb.checked=true;
  var sw=document.createElement('span'); sw.className='sw'; sw.style.background=colour;
  var tx=document.createElement('span'); tx.textContent=name;
  lab.appendChild(cb); lab.appendChild(sw); lab.appendChild(tx);
  cb.addEventListener('change',function(){ visible[name]=cb.checked; lab.className=cb.checked?'':'off'; redraw(); });
  legend.appendChild(lab);
}
for(i=0;i<D.methods.length;i++) legendItem(D.methods[i].name,D.methods[i].colour);
if(D.truth) legendItem('truth',D.truth.colour);
function setAll(on){
  var labs=legend.querySelectorAll('label');
  for(var j=0;j<labs.length;j++){ var cb=labs[j].querySelector('input'); cb.checked=on; labs[j].className=on?'':'off'; visible[labs[j].getAttribute('data-method')]=on; }
  redraw();
}
var bAll=document.createElement('button'); bAll.textContent='all'; bAll.addEventListener('click',function(){setAll(true);});
var bNone=document.createElement('button'); bNone.textContent='none'; bNone.addEventListener('click',function(){setAll(false);});
legend.appendChild(bAll); legend.appendChild(bNone);
// ---- map: Web Mercator in zoom-0 world pixels (0..256), tiles as plain <img> -----------------------
var mapDiv=document.getElementById('map'), tilesDiv=document.getElementById('tiles');
var mapSvg=el('svg',{'xmlns':NS},mapDiv);
var mapNote=document.getElementById('map-note');
function wx(lon){ return (lon+180)/360*256; }
function wy(lat){ var s=Math.sin(lat*Math.PI/180); s=Math.max(-0.9999,Math.min(0.9999,s)); return (0.5-Math.log((1+s)/(1-s))/(4*Math.PI))*256; }
var layers=[];
for(i=0;i<D.methods.length;i++) layers.push(D.methods[i]);
if(D.truth) layers.push(D.truth);
var proj=[];  // per layer: arrays of world x/y (null = pen up)
for(i=0;i<layers.length;i++){
  var L=layers[i], xs=[], ys=[];
  for(var j=0;j<L.lat.length;j++){
    if(fin(L.lat[j])&&fin(L.lon[j])){ xs.push(wx(L.lon[j])); ys.push(wy(L.lat[j])); } else { xs.push(null); ys.push(null); }
  }
  proj.push({x:xs,y:ys});
}
var view={z:16,cx:128,cy:128};
function fit(){
  var x0=Infinity,x1=-Infinity,y0=Infinity,y1=-Infinity;
  for(var a=0;a<layers.length;a++){
    if(!visible[layers[a].name]) continue;
    var P=proj[a];
    for(var b=0;b<P.x.length;b++) if(P.x[b]!==null){ x0=Math.min(x0,P.x[b]); x1=Math.max(x1,P.x[b]); y0=Math.min(y0,P.y[b]); y1=Math.max(y1,P.y[b]); }
  }
  if(!isFinite(x0)) return;
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560;
  var dx=Math.max(x1-x0,1e-9), dy=Math.max(y1-y0,1e-9);
  var z=Math.floor(Math.log2(Math.min(0.92*W/dx,0.92*H/dy)));
  view.z=Math.max(1,Math.min(19,z)); view.cx=(x0+x1)/2; view.cy=(y0+y1)/2;
}
var tileCache={}, tilesOk=0, tilesFailed=0;
var tilesWanted=D.tiles.enabled && navigator.onLine;
function drawTiles(W,H,s){
  if(!tilesWanted) return;
  var z=view.z, n=Math.pow(2,z);
  var left=view.cx*s-W/2, top=view.cy*s-H/2;
  var tx0=Math.floor(left/256), tx1=Math.floor((left+W)/256), ty0=Math.max(0,Math.floor(top/256)), ty1=Math.min(n-1,Math.floor((top+H)/256));
  var keep={};
  for(var tx=tx0;tx<=tx1;tx++) for(var ty=ty0;ty<=ty1;ty++){
    var key=z+'/'+tx+'/'+ty;
    keep[key]=true;
    var img=tileCache[key];
    if(!img){
      img=document.createElement('img');
      img.alt=''; img.decoding='async';
      img.onload=function(){ tilesOk++; var at=document.getElementById('attrib'); if(at) at.hidden=false; updateNote(); };
      img.onerror=function(){ this.style.display='none'; tilesFailed++; updateNote(); };
      var xx=((tx%n)+n)%n;
      img.src=D.tiles.url.replace('{z}',z).replace('{x}',xx).replace('{y}',ty);
      tileCache[key]=img; tilesDiv.appendChild(img);
    }
    img.style.left=(tx*256-left)+'px'; img.style.top=(ty*256-top)+'px';
  }
  for(var k in tileCache) if(!keep[k]){ if(tileCache[k].parentNode) tileCache[k].parentNode.removeChild(tileCache[k]); delete tileCache[k]; }
}
function updateNote(){
  var t;
  if(!D.tiles.enabled) t='map tiles off; tracks on a plain grid';
  else if(!navigator.onLine) t='offline: no map tiles; tracks on a plain grid';
  else if(tilesOk===0&&tilesFailed>0) t='map tiles could not be loaded; tracks on a plain grid';
  else t='';
  mapNote.textContent=t+(t?' | ':'')+'scale: '+scaleText;
  mapNote.setAttribute('data-tiles-ok',String(tilesOk));
  mapNote.setAttribute('data-tiles-failed',String(tilesFailed));
}
var scaleText='';
function drawMap(){
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560, s=Math.pow(2,view.z);
  clear(mapSvg);
  mapSvg.setAttribute('viewBox','0 0 '+W+' '+H);
  var ox=W/2-view.cx*s, oy=H/2-view.cy*s;
  var order=[];  // truth first (below), then methods in order
  if(D.truth) order.push(layers.length-1);
  for(var a=0;a<D.methods.length;a++) order.push(a);
  for(var o=0;o<order.length;o++){
    var li=order[o], Lr=layers[li], P=proj[li], dd=[], pen=false;
    for(var b=0;b<P.x.length;b++){
      if(P.x[b]===null){ pen=false; continue; }
      dd.push((pen?'L':'M')+(P.x[b]*s+ox).toFixed(1)+' '+(P.y[b]*s+oy).toFixed(1));
      pen=true;
    }
    var isTruth=(Lr.name==='truth');
    var path=el('path',{'data-method':Lr.name,'d':dd.join(''),'fill':'none','stroke':Lr.colour,
      'stroke-width':isTruth?3:2,'stroke-linejoin':'round','stroke-linecap':'round','stroke-opacity':isTruth?0.9:0.85},mapSvg);
    if(isTruth) path.setAttribute('stroke-dasharray','7 4');
    if(!visible[Lr.name]) path.style.display='none';
    el('title',{},path,Lr.name);
  }
  // scale bar: metres per pixel at the centre latitude
  var lat=Math.atan(Math.sinh(Math.PI*(1-2*view.cy/256)))*180/Math.PI;
  var mpp=156543.03392*Math.cos(lat*Math.PI/180)/s;
  var len=niceStep(120*mpp,1); if(len/mpp>140) len/=2;
  var px=len/mpp;
  var g=el('g',{'class':'scale'},mapSvg);
  el('rect',{'x':10,'y':H-46,'width':px+16,'height':22,'fill':'#fff','fill-opacity':0.8},g);
  el('path',{'d':'M18 '+(H-30)+'v6h'+px.toFixed(1)+'v-6','fill':'none','stroke':'#222','stroke-width':2},g);
  el('text',{'x':18+px/2,'y':H-32,'text-anchor':'middle','font-size':11},g,(len>=1000?(len/1000)+' km':len+' m'));
  scaleText=(len>=1000?(len/1000)+' km':len+' m')+' bar, zoom '+view.z;
  marks=el('g',{'class':'marks'},mapSvg);
  drawMarks();
  drawTiles(W,H,s);
  updateNote();
}
// Positions of the visible methods at the epoch under the chart cursor (markT), as dots on the map.
var markT=null, marks=null;
function drawMarks(){
  if(!marks) return;
  clear(marks);
  if(markT===null) return;
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560, s=Math.pow(2,view.z);
  var ox=W/2-view.cx*s, oy=H/2-view.cy*s;
  for(var a=0;a<D.methods.length;a++){
    var M=D.methods[a]; if(!visible[M.name]) continue;
    var j=nearest(M.t,markT); if(j<0||proj[a].x[j]===null) continue;
    el('circle',{'data-mark':M.name,'cx':(proj[a].x[j]*s+ox).toFixed(1),'cy':(proj[a].y[j]*s+oy).toFixed(1),'r':5,
      'fill':M.colour,'stroke':'#fff','stroke-width':1.5},marks);
  }
}

// map interaction: wheel zoom about the cursor, drag to pan, buttons
mapDiv.addEventListener('wheel',function(ev){
  ev.preventDefault();
  var r=mapDiv.getBoundingClientRect(), W=r.width, H=r.height, s=Math.pow(2,view.z);
  var mx=view.cx+(ev.clientX-r.left-W/2)/s, my=view.cy+(ev.clientY-r.top-H/2)/s;
  var z=Math.max(1,Math.min(19,view.z+(ev.deltaY<0?1:-1)));
  var s2=Math.pow(2,z);
  view.cx=mx-(ev.clientX-r.left-W/2)/s2; view.cy=my-(ev.clientY-r.top-H/2)/s2; view.z=z;
  drawMap();
},{passive:false});
var drag=null;
mapDiv.addEventListener('mousedown',function(ev){ if(ev.target.tagName==='BUTTON') return; drag={x:ev.clientX,y:ev.clientY,cx:view.cx,cy:view.cy}; mapDiv.className='drag'; ev.preventDefault(); });
window.addEventListener('mousemove',function(ev){ if(!drag) return; var s=Math.pow(2,view.z); view.cx=drag.cx-(ev.clientX-drag.x)/s; view.cy=drag.cy-(ev.clientY-drag.y)/s; drawMap(); });
window.addEventListener('mouseup',function(){ drag=null; mapDiv.className=''; });
function zoomBy(dz){ view.z=Math.max(1,Math.min(19,view.z+dz)); drawMap(); }
document.getElementById('zoom-in').addEventListener('click',function(){zoomBy(1);});
document.getElementById('zoom-out').addEventListener('click',function(){zoomBy(-1);});
document.getElementById('zoom-fit').addEventListener('click',function(){fit(); drawMap();});
// ---- line / step charts ----------------------------------------------------------------------
function frame(svg,H,xr,yr,xlabel,ylabel,CW,intY){
  clear(svg);
  svg.setAttribute('viewBox','0 0 '+CW+' '+H);
  var m={l:64,r:16,t:12,b:42}, pw=CW-m.l-m.r, ph=H-m.t-m.b;
  var X=function(v){ return m.l+(v-xr[0])/(xr[1]-xr[0])*pw; };
  var Y=function(v){ return m.t+ph-(v-yr[0])/(yr[1]-yr[0])*ph; };
  var xs=niceStep(xr[1]-xr[0],CW/120), ys=niceStep(yr[1]-yr[0],6), v;
  if(intY) ys=Math.max(1,Math.round(ys));
  for(v=Math.ceil(xr[0]/xs)*xs; v<=xr[1]+1e-9*xs; v+=xs){
    el('line',{'class':'grid','x1':X(v),'x2':X(v),'y1':m.t,'y2':m.t+ph},svg);
    el('text',{'x':X(v),'y':m.t+ph+16,'text-anchor':'middle'},svg,fmt(v,xs));
  }
  for(v=Math.ceil(yr[0]/ys)*ys; v<=yr[1]+1e-9*ys; v+=ys){
    el('line',{'class':'grid','x1':m.l,'x2':m.l+pw,'y1':Y(v),'y2':Y(v)},svg);
    el('text',{'x':m.l-6,'y':Y(v)+4,'text-anchor':'end'},svg,fmt(v,ys));
  }
  el('rect',{'x':m.l,'y':m.t,'width':pw,'height':ph,'fill':'none','class':'axis'},svg);
  el('text',{'x':m.l+pw/2,'y':H-6,'text-anchor':'middle'},svg,xlabel);
  el('text',{'x':14,'y':m.t+ph/2,'text-anchor':'middle','transform':'rotate(-90 14 '+(m.t+ph/2)+')'},svg,ylabel);
  var clip='clip-'+svg.id;
  var defs=el('defs',{},svg), cp=el('clipPath',{'id':clip},defs);
  el('rect',{'x':m.l,'y':m.t,'width':pw,'height':ph},cp);
  return {X:X,Y:Y,g:el('g',{'clip-path':'url(#'+clip+')'},svg),left:m.l,top:m.t,pw:pw,ph:ph,
          Xinv:function(px){ return xr[0]+(px-m.l)/pw*(xr[1]-xr[0]); }};
}
// Read-out under the cursor: a vertical line and each visible method's value at the nearest epoch.
function hover(svg,f,key,unit,decimals){
  var vline=el('line',{'x1':0,'x2':0,'y1':f.top,'y2':f.top+f.ph,'stroke':'#555','stroke-dasharray':'3 3','visibility':'hidden','pointer-events':'none'},svg);
  var box=el('g',{'class':'readout','visibility':'hidden','pointer-events':'none'},svg);
  var ov=el('rect',{'class':'overlay','x':f.left,'y':f.top,'width':f.pw,'height':f.ph,'fill':'transparent'},svg);
  ov.addEventListener('mousemove',function(ev){
    var ctm=svg.getScreenCTM(); if(!ctm) return;
    var pt=svg.createSVGPoint(); pt.x=ev.clientX; pt.y=ev.clientY; pt=pt.matrixTransform(ctm.inverse());
    var t=f.Xinv(pt.x), lines=[], tt=null;
    for(var a=0;a<D.methods.length;a++){
      var M=D.methods[a]; if(!visible[M.name]) continue;
      var j=nearest(M.t,t); if(j<0) continue;
      if(tt===null) tt=M.t[j];
      lines.push([M.colour,M.name+': '+(fin(M[key][j])?M[key][j].toFixed(decimals)+' '+unit:'no value')]);
    }
    clear(box);
    if(tt===null) return;
    var x=f.X(tt), w=190, h=18+16*lines.length, bx=(x+w+12>f.left+f.pw)?x-w-8:x+8;
    vline.setAttribute('x1',x); vline.setAttribute('x2',x); vline.setAttribute('visibility','visible');
    el('rect',{'x':bx,'y':f.top+4,'width':w,'height':h,'fill':'#fff','fill-opacity':0.92,'stroke':'#bbb'},box);
    el('text',{'x':bx+8,'y':f.top+18,'font-weight':'bold'},box,'t = '+tt.toFixed(1)+' s');
    for(var k=0;k<lines.length;k++){
      el('rect',{'x':bx+8,'y':f.top+26+16*k,'width':10,'height':4,'fill':lines[k][0]},box);
      el('text',{'x':bx+24,'y':f.top+32+16*k},box,lines[k][1]);
    }
    box.setAttribute('visibility','visible');
    markT=tt; drawMarks();
  });
  ov.addEventListener('mouseleave',function(){ vline.setAttribute('visibility','hidden'); box.setAttribute('visibility','hidden'); markT=null; drawMarks(); });
}
function seriesPath(f,xs,ys,step){
  var d=[], pen=false, py=0;
  for(var j=0;j<xs.length;j++){
    if(!fin(xs[j])||!fin(ys[j])){ pen=false; continue; }
    var x=f.X(xs[j]).toFixed(1), y=f.Y(ys[j]).toFixed(1);
    if(!pen) d.push('M'+x+' '+y); else if(step) d.push('H'+x+'V'+y); else d.push('L'+x+' '+y);
    pen=true; py=y;
  }
  return d.join('');
}
// Values of `key` against time for every method; y from min(0, lowest) to the highest visible value,
// both limited to +-ycap(key) when ycap is given.
function lineChart(id,key,H,ylabel,step,ycap){
  var svg=document.getElementById(id); if(!svg) return;
  var x0=Infinity,x1=-Infinity,y0=0,y1=0,any=false;
  for(var a=0;a<D.methods.length;a++){
    var M=D.methods[a];
    for(var j=0;j<M.t.length;j++){
      if(!fin(M.t[j])) continue;
      x0=Math.min(x0,M.t[j]); x1=Math.max(x1,M.t[j]);
      if(visible[M.name]&&fin(M[key][j])){ y1=Math.max(y1,M[key][j]); y0=Math.min(y0,M[key][j]); any=true; }
    }
  }
  if(!isFinite(x0)){ x0=0; x1=1; }
  if(x1<=x0) x1=x0+1;
  if(!any) y1=1;
  if(ycap){ var c=ycap(key); y1=Math.min(y1,c); y0=Math.max(y0,-c); }
  if(y1<=y0) y1=y0+1;
  var pad=0.05*(y1-y0);
  var f=frame(svg,H,[x0,x1],[y0<0?y0-pad:0,y1+pad],'time since first epoch [s]',ylabel,1240,key==='sats');
  for(var b=0;b<D.methods.length;b++){
    var Mb=D.methods[b];
    var p=el('path',{'data-method':Mb.name,'d':seriesPath(f,Mb.t,Mb[key],step),'fill':'none','stroke':Mb.colour,'stroke-width':1.6,'stroke-linejoin':'round'},f.g);
    if(!visible[Mb.name]) p.style.display='none';
    el('title',{},p,Mb.name);
  }
  hover(svg,f,key,key==='sats'?'':'m',key==='sats'?0:2);
}
// Error axis: up to the largest visible value, but at most 3x the 95th percentile of the visible
// errors so one outlier does not flatten every curve (the cut is said under the chart).
function errCap(){
  var all=[];
  for(var a=0;a<D.methods.length;a++){ var M=D.methods[a]; if(!visible[M.name]) continue; for(var j=0;j<M.err.length;j++) if(fin(M.err[j])) all.push(M.err[j]); }
  if(all.length<20) return Infinity;
  all.sort(function(p,q){return p-q;});
  var cap=3*all[Math.floor(0.95*(all.length-1))], mx=all[all.length-1];
  document.getElementById('err-cap').textContent= mx>cap ? ('axis cut at '+cap.toFixed(1)+' m (largest visible error '+mx.toFixed(1)+' m).') : '';
  return cap;
}
function histChart(id,h){
  var svg=document.getElementById(id); if(!svg) return;
  var H=340, ymax=1, a, j;
  for(a=0;a<h.series.length;a++) if(visible[h.series[a].name]) for(j=0;j<h.series[a].counts.length;j++) ymax=Math.max(ymax,h.series[a].counts[j]);
  var f=frame(svg,H,[h.lo,h.hi],[0,ymax*1.05],h.label,'count',620,true);
  var w=(h.hi-h.lo)/h.bins;
  for(a=0;a<h.series.length;a++){
    var S=h.series[a], colour=null;
    for(j=0;j<D.methods.length;j++) if(D.methods[j].name===S.name) colour=D.methods[j].colour;
    var d='M'+f.X(h.lo).toFixed(1)+' '+f.Y(0).toFixed(1);
    for(j=0;j<S.counts.length;j++) d+='V'+f.Y(S.counts[j]).toFixed(1)+'H'+f.X(h.lo+(j+1)*w).toFixed(1);
    d+='V'+f.Y(0).toFixed(1);
    var p=el('path',{'data-method':S.name,'d':d,'fill':colour||'#444','fill-opacity':0.08,'stroke':colour||'#444','stroke-width':1.6},f.g);
    if(!visible[S.name]) p.style.display='none';
    el('title',{},p,S.name+': n='+S.n+', mean '+S.mean+', std '+S.std+', outside range '+(S.below+S.above));
  }
  var cap=document.getElementById(id+'-cap');
  if(cap){
    var parts=[];
    for(a=0;a<h.series.length;a++) if(visible[h.series[a].name]){ var T=h.series[a]; parts.push(T.name+': n='+T.n+', mean '+T.mean+', std '+T.std+(T.below+T.above?(', '+(T.below+T.above)+' outside'):'')); }
    cap.textContent='range '+h.lo+' .. '+h.hi+', '+h.bins+' bins. '+parts.join('; ');
  }
}
function redraw(){
  drawMap();
  lineChart('chart-error','err',320,'horizontal error [m]',false,errCap);
  lineChart('chart-sats','sats',220,'satellites',true,null);
  for(var k=0;k<D.hist.length;k++) histChart('hist-'+D.hist[k].kind,D.hist[k]);
  for(var q=0;q<hooks.length;q++) hooks[q]();
  var rows=document.querySelectorAll('#stats tbody tr, #run-stats tbody tr');
  for(var r=0;r<rows.length;r++){ var nm=rows[r].getAttribute('data-method'); rows[r].className=(visible[nm]===false)?'off':''; }
}
// The other panels (report_panels.js, the same script element) register their drawing here.
var hooks=[];
window.canyonReport={D:D,NS:NS,visible:visible,el:el,clear:clear,fin:fin,niceStep:niceStep,nearest:nearest,fmt:fmt,
  frame:frame,hover:hover,seriesPath:seriesPath,lineChart:lineChart,hooks:hooks,redraw:function(){ redraw(); },
  start:function(){ fit(); redraw(); }};
window.addEventListener('resize',function(){ drawMap(); });
// run.json: pretty-print if it parses, and name the dataset in the header.
var rj=document.getElementById('run-json');
if(rj){
  try{
    var J=JSON.parse(rj.textContent);
    rj.textContent=JSON.stringify(J,null,2);
    var name=J&&(J.dataset||J.dataset_name||J.name||J.input);
    if(typeof name==='string') document.getElementById('dataset').textContent='dataset: '+name+' | ';
  }catch(e){ /* not JSON: shown as it is */ }
}
})();
